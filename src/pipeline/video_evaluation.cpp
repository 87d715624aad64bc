#include "duet/pipeline/video_evaluation.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <set>

#include "duet/body/body_model.hpp"
#include "duet/core/parallel.hpp"
#include "duet/io/error.hpp"
#include "duet/render/body_renderer.hpp"
#include "duet/vision/video_io.hpp"

namespace duet {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int pelvis_vertex() {
  const auto& names = body_vertex_names();
  return static_cast<int>(std::find(names.begin(), names.end(), "pelvis") - names.begin());
}

double median_of(std::vector<double> values) {
  if (values.empty()) return kNaN;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(values.begin(),
                                          values.begin() + static_cast<std::ptrdiff_t>(mid)));
}

double mean_of(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

cv::Rect2d box_of(const MotBox& b) { return {b.left_px, b.top_px, b.width_px, b.height_px}; }

cv::Rect2d clipped(const cv::Rect2d& box, int width, int height) {
  return box & cv::Rect2d(0.0, 0.0, width, height);
}

// The person's stay: the truth's boxes from the first scored one on, indexed by frame.
struct Stay {
  long id = 0;
  long first = 0;
  long last = 0;
  std::vector<std::optional<MotBox>> boxes;  // [frame − first]
};

Stay stay_of(const MotTruth& truth, long id, long max_frames) {
  Stay s;
  s.id = id;
  const std::vector<MotBox> all = truth.boxes_of(id);
  const auto first =
      std::find_if(all.begin(), all.end(), [](const MotBox& b) { return !b.ignore; });
  if (first == all.end()) return s;
  s.first = first->frame;
  s.last = all.back().frame;
  if (max_frames > 0) s.last = std::min(s.last, s.first + max_frames - 1);
  s.boxes.resize(static_cast<std::size_t>(s.last - s.first + 1));
  for (auto b = first; b != all.end() && b->frame <= s.last; ++b)
    s.boxes[static_cast<std::size_t>(b->frame - s.first)] = *b;
  return s;
}

void summarise(PersonScore& p, double off_error_m) {
  std::vector<double> errors, ious;
  double worst = -1.0;
  for (const ScoredFrame& f : p.frames) {
    if (!f.scored) continue;
    errors.push_back(f.ground_error_m);
    ious.push_back(f.iou);
    if (f.ground_error_m > worst) {
      worst = f.ground_error_m;
      p.worst_frame = f.frame;
    }
    if (f.ground_error_m > off_error_m) ++p.frames_off;
  }
  p.scored_frames = static_cast<long>(errors.size());
  p.mean_ground_error_m = mean_of(errors);
  p.median_ground_error_m = median_of(errors);
  p.max_ground_error_m = errors.empty() ? kNaN : worst;
  p.mean_iou = mean_of(ious);
  p.lost = !errors.empty() && errors.back() > off_error_m;
}

}  // namespace

FootageTrackingOptions default_video_evaluation_tracking() {
  FootageTrackingOptions o;
  o.session.follow_margin = 0.35;
  return o;
}

std::vector<std::string> VideoEvaluationOptions::problems() const {
  std::vector<std::string> out;
  for (const std::string& p : tracking.problems()) out.push_back("tracking: " + p);
  if (tracking.session.start)
    out.emplace_back("tracking: session: start must be empty (every person starts by itself)");
  if (!(roi_growth >= 0.0 && roi_growth <= 10.0))
    out.push_back(fmt::format("roi_growth must be in [0, 10], got {}", roi_growth));
  if (!(off_error_m > 0.0) || !std::isfinite(off_error_m))
    out.push_back(fmt::format("off_error_m must be positive, got {}", off_error_m));
  if (max_frames < 0) out.push_back(fmt::format("max_frames must be ≥ 0, got {}", max_frames));
  if (threads < 0) out.push_back(fmt::format("threads must be ≥ 0, got {}", threads));
  if (!(mm_per_truth_unit > 0.0) || !std::isfinite(mm_per_truth_unit))
    out.push_back(fmt::format("mm_per_truth_unit must be positive, got {}", mm_per_truth_unit));
  const Eigen::Matrix3d& m = duet_from_truth_world;
  if (!m.allFinite() || !(m * m.transpose()).isIdentity(1e-9) || !(m.determinant() > 0.0))
    out.emplace_back("duet_from_truth_world must be a rotation");
  std::set<long> seen;
  for (const long id : persons)
    if (!seen.insert(id).second) out.push_back(fmt::format("persons names {} twice", id));
  return out;
}

void VideoEvaluationOptions::validate() const { throw_problems("video evaluation", problems()); }

double box_iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  if (!(a.width > 0.0 && a.height > 0.0 && b.width > 0.0 && b.height > 0.0)) return 0.0;
  const double overlap = (a & b).area();
  return overlap / (a.area() + b.area() - overlap);
}

double ground_error(const Eigen::Vector3d& world_mm, const Eigen::Vector3d& truth,
                    const Eigen::Matrix3d& duet_from_truth, double mm_per_truth_unit) {
  const Eigen::Vector3d t = duet_from_truth * truth * mm_per_truth_unit;
  return std::hypot(world_mm.x() - t.x(), world_mm.z() - t.z()) / mm_per_truth_unit;
}

cv::Rect grown_region(const cv::Rect2d& box, double growth, int width, int height) {
  const double dx = 0.5 * growth * box.width, dy = 0.5 * growth * box.height;
  const int x0 = static_cast<int>(std::floor(box.x - dx));
  const int y0 = static_cast<int>(std::floor(box.y - dy));
  const int x1 = static_cast<int>(std::ceil(box.x + box.width + dx));
  const int y1 = static_cast<int>(std::ceil(box.y + box.height + dy));
  return cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, width, height);
}

VideoEvaluation evaluate_video_tracking(const Camera& camera, const MotionModel& model,
                                        const MotTruth& truth,
                                        const VideoEvaluationOptions& options,
                                        const VideoEvaluationCallback& on_progress) {
  options.validate();
  VideoEvaluation out;
  FootageTrackingOptions base = options.tracking;
  if (base.fps_overrides_video) {
    out.fps_source = "option";
  } else if (truth.fps) {
    base.fps = *truth.fps;
    base.fps_overrides_video = true;
    out.fps_source = "truth";
  } else {
    out.fps_source = "video";
  }
  long video_frames = -1;
  {
    FrameSource source(base.footage);
    source.folder_fps = base.fps;
    out.fps = base.fps_overrides_video || source.fps() <= 0.0 ? base.fps : source.fps();
    video_frames = source.frame_count();
  }

  std::vector<long> ids = options.persons;
  const std::vector<long> known = truth.person_ids();
  std::vector<Stay> stays;
  std::vector<std::string> problems;
  if (ids.empty()) {
    for (const long id : known) {
      Stay s = stay_of(truth, id, options.max_frames);
      if (!s.boxes.empty()) stays.push_back(std::move(s));
    }
  } else {
    std::sort(ids.begin(), ids.end());
    for (const long id : ids) {
      if (!std::binary_search(known.begin(), known.end(), id)) {
        problems.push_back(fmt::format("person {} is not in the truth", id));
        continue;
      }
      Stay s = stay_of(truth, id, options.max_frames);
      if (s.boxes.empty())
        problems.push_back(fmt::format("person {} has only ignored boxes", id));
      else
        stays.push_back(std::move(s));
    }
  }
  if (stays.empty() && problems.empty()) problems.emplace_back("the truth has no scored box");
  for (const Stay& s : stays)
    if (video_frames > 0 && s.last > video_frames)
      problems.push_back(fmt::format("person {} has a box in frame {}, past the video's {} frames",
                                     s.id, s.last, video_frames));
  if (!problems.empty())
    throw InvalidArgument(fmt::format("video evaluation; {}", fmt::join(problems, "; ")));

  // Longest stays first, so the threads finish together; results land by index.
  std::vector<std::size_t> order(stays.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return stays[a].boxes.size() > stays[b].boxes.size();
  });
  const int threads = resolve_thread_count(options.threads);
  const int person_threads = std::min<int>(threads, static_cast<int>(stays.size()));
  const int tracker_threads = std::max(1, threads / person_threads);

  VideoEvaluationProgress progress;
  progress.persons_total = static_cast<int>(stays.size());
  for (const Stay& s : stays) progress.frames_total += static_cast<long>(s.boxes.size());
  std::mutex progress_mutex;
  const int pelvis = pelvis_vertex();

  out.persons.resize(stays.size());
  parallel_for(order.size(), person_threads, [&](std::size_t job, int /*worker*/) {
    const std::size_t index = order[job];
    const Stay& stay = stays[index];
    PersonScore& person = out.persons[index];
    person.id = stay.id;
    person.first_frame = stay.first;
    person.last_frame = stay.last;
    FootageTrackingOptions o = base;
    o.start_frame = stay.first - 1;
    o.max_frames = stay.last - stay.first + 1;
    o.session.region =
        grown_region(box_of(*stay.boxes.front()), options.roi_growth, camera.width, camera.height);
    o.session.tracker.annealing.threads = tracker_threads;
    const BodyRenderer renderer(camera);
    cv::Mat mask;
    const auto on_frame = [&](const SessionFrame& f, const FootageProgress&) {
      ScoredFrame s;
      s.frame = stay.first + f.frame;
      const auto& box = stay.boxes[static_cast<std::size_t>(f.frame)];
      const Eigen::Vector3d pelvis_mm =
          f.tracked.vertices_mm.col(pelvis).allFinite()
              ? Eigen::Vector3d(f.tracked.vertices_mm.col(pelvis))
              : Eigen::Vector3d(f.tracked.state.x_mm, 0.0, f.tracked.state.z_mm);
      const Eigen::Vector3d on_floor(pelvis_mm.x(), 0.0, pelvis_mm.z());
      const Eigen::Vector3d in_truth =
          options.duet_from_truth_world.transpose() * on_floor / options.mm_per_truth_unit;
      s.estimate_ground = in_truth.head<2>();
      renderer.silhouette(f.cones, mask);
      const cv::Rect drawn = cv::boundingRect(mask);
      s.estimate_box = cv::Rect2d(drawn.x, drawn.y, drawn.width, drawn.height);
      s.truth_ground.setConstant(kNaN);
      s.ground_error_m = kNaN;
      s.iou = kNaN;
      if (box) {
        s.truth_box = box_of(*box);
        s.truth_ground = Eigen::Vector2d(box->x, box->y);
        if (!box->ignore) {
          s.scored = true;
          s.ground_error_m = ground_error(pelvis_mm, Eigen::Vector3d(box->x, box->y, box->z),
                                          options.duet_from_truth_world, options.mm_per_truth_unit);
          s.iou = box_iou(s.estimate_box, clipped(s.truth_box, camera.width, camera.height));
        }
      }
      s.cones = f.cones;
      person.frames.push_back(std::move(s));
      if (on_progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        ++progress.frames_done;
        on_progress(progress);
      }
    };
    FootageTrack track;
    try {
      track = track_footage(camera, model, o, on_frame);
    } catch (const NumericalError& e) {
      throw NumericalError(fmt::format("person {}: {}", stay.id, e.what()));
    }
    person.start = track.automatic_start;
    person.tracking_seconds = track.tracking_seconds;
    summarise(person, options.off_error_m);
    if (on_progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      ++progress.persons_done;
      on_progress(progress);
    }
  });

  std::vector<double> errors, ious, means;
  for (const PersonScore& p : out.persons) {
    for (const ScoredFrame& f : p.frames) {
      if (!f.scored) continue;
      errors.push_back(f.ground_error_m);
      ious.push_back(f.iou);
    }
    out.frames_off += p.frames_off;
    means.push_back(p.mean_ground_error_m);
  }
  out.scored_frames = static_cast<long>(errors.size());
  out.mean_ground_error_m = mean_of(errors);
  out.median_ground_error_m = median_of(errors);
  out.max_ground_error_m = errors.empty() ? kNaN : *std::max_element(errors.begin(), errors.end());
  out.mean_iou = mean_of(ious);
  out.mean_of_person_means_m = mean_of(means);
  return out;
}

}  // namespace duet
