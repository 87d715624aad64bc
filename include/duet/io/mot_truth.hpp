// Ground truth of people in a video in the MOTChallenge layout (MOT15 `gt.txt`, Milan et al.,
// "MOTChallenge 2015"): one box a line, `frame,id,bb_left,bb_top,bb_width,bb_height,flag,x,y,z`,
// and the sequence's `seqinfo.ini` beside it, read for its frame rate. What `duet eval track
// --truth` scores the tracker against.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace duet {

/// One annotated box. `frame` is 1-based (frame 1 = the video's first frame); the box is in
/// pixels (left, top, width, height, width and height > 0); `ignore` is the flag column's 0 (a
/// box not to be scored); x, y, z the person's position in the world frame of the sequence's
/// calibration, in the file's unit (metres in MOT15's 3D ground truth, z up).
struct MotBox {
  long frame = 0;
  long id = 0;
  double left_px = 0.0;
  double top_px = 0.0;
  double width_px = 0.0;
  double height_px = 0.0;
  bool ignore = false;
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  std::int64_t line = 0;  ///< 1-based line of the file it came from
};

/// The boxes in file order; each (frame, id) at most once.
struct MotTruth {
  std::vector<MotBox> boxes;
  /// seqinfo.ini's frameRate (frames/s) when it was read and has one.
  std::optional<double> fps;
  /// The ids, ascending.
  std::vector<long> person_ids() const;
  /// One person's boxes, by frame.
  std::vector<MotBox> boxes_of(long id) const;
};

/// Parses gt.txt text. Blank lines are skipped. Every other line needs exactly 10
/// comma-separated fields: frame and id whole numbers (frame ≥ 1, id ≥ 0), the box finite with
/// width and height > 0, flag 0 or 1, x, y, z finite. Throws ParseError(source_name, line, what
/// was expected) for a bad line, a (frame, id) seen before, or text with no boxes.
MotTruth parse_mot_truth(std::string_view text, const std::string& source_name);

/// The [Sequence] keys of a MOTChallenge seqinfo.ini that matter here.
struct MotSequenceInfo {
  std::optional<double> frame_rate;  ///< frameRate, frames/s (> 0)
  std::optional<long> length;        ///< seqLength, frames (≥ 1)
  std::optional<int> width;          ///< imWidth, px
  std::optional<int> height;         ///< imHeight, px
};

/// Parses seqinfo.ini text: `[section]` headers, `key=value` lines (spaces around either
/// allowed), blank lines and lines starting with ';' or '#' skipped; other keys are ignored.
/// Throws ParseError(source_name, line, …) for a line that is none of these, or a frameRate,
/// seqLength, imWidth or imHeight that is not a positive number (whole, but for frameRate).
MotSequenceInfo parse_mot_sequence_info(std::string_view text, const std::string& source_name);

/// Reads a gt file and, when a seqinfo.ini sits in the same folder, its frame rate into
/// MotTruth::fps (MOTChallenge keeps gt/gt.txt beside seqinfo.ini one level up: both places are
/// looked in, the gt file's own folder first). Throws IoError (unreadable) and ParseError.
MotTruth read_mot_truth(const std::filesystem::path& path);

}  // namespace duet
