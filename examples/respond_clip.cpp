// The character's response through duet's library: a response model chosen and trained on the
// hhi handshakes of pairs of people 0–3 (leader as A, follower as B), as `duet train dual` does,
// answers the leader of pair 4's first handshake; B's generated poses are written as pose CSV
// and compared with the real follower.
// Usage: respond_clip HHI_FOLDER OUT.csv
#include <algorithm>
#include <cstdio>
#include <duet/duet.hpp>
#include <optional>

namespace {

// Both people with their gaps filled, at 30 frames/s, cut to the same length. Lenient: a few
// hhi files end in a cut-off line, which is dropped (with a warning, not shown here).
duet::TrainingPair read_pair(const duet::hhi::Recording& recording) {
  duet::ReadOptions read;
  read.lenient = true;
  std::vector<std::string> warnings;
  duet::hhi::Pair pair = duet::hhi::read_pair(recording, read, warnings);
  for (duet::MotionClip* clip : {&pair.a, &pair.b}) {
    duet::fill_gaps(*clip);
    *clip = duet::resample(*clip, 30.0);
  }
  const Eigen::Index frames = std::min(pair.a.frames(), pair.b.frames());
  return {duet::slice_frames(pair.a, 0, frames), duet::slice_frames(pair.b, 0, frames)};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: respond_clip HHI_FOLDER OUT.csv\n");
    return 2;
  }
  try {
    std::vector<duet::NamedPair> training;
    std::vector<int> people;  // inner validation leaves one pair of people out at a time
    std::optional<duet::TrainingPair> held_out;
    for (const duet::hhi::Recording& recording : duet::hhi::list_recordings(argv[1])) {
      if (recording.action != "shaking") continue;
      if (recording.pair != 4) {
        training.push_back({"", read_pair(recording)});
        people.push_back(recording.pair);
      } else if (!held_out) {
        held_out = read_pair(recording);
      }
    }
    if (training.empty() || !held_out) {
      std::fprintf(stderr, "respond_clip: %s lacks the handshakes of pairs 0-4\n", argv[1]);
      return 1;
    }
    const duet::ResponseChoice choice = duet::choose_response_model(training, people, {});
    const duet::DualHmm& model = choice.model;
    // The settings the choice recorded in the model.
    const duet::ResponseResult response = duet::respond(model, held_out->a);
    duet::write_pose_csv(argv[2], response.b);
    const Eigen::VectorXd error_mm =
        duet::per_frame_error_mm(response.b.positions_mm, held_out->b.positions_mm);
    std::printf("%zu training pairs, chose %s: %ld frames of B in %s, mean error %.0f mm\n",
                training.size(), choice.chosen.c_str(),
                static_cast<long>(response.b.frames()), argv[2], error_mm.mean());
  } catch (const duet::Error& e) {
    std::fprintf(stderr, "respond_clip: %s\n", e.what());
    return 1;
  }
  return 0;
}
