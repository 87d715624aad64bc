// The hhi human–human interaction recordings (Bütepage et al.; ../shared/data/README.md):
// four actions, pairs of people 0–4, two recordings each, 8 upper-body joints per user, and
// annotation.txt naming each recording's leader, who becomes person A (docs/io.md §Formats).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "duet/io/motion_clip.hpp"
#include "duet/io/motion_file.hpp"

namespace duet::hhi {

inline constexpr int kJointCount = 8;

/// The point names of the 8 joints, in file order: "torso", "head", "shoulder_3",
/// "shoulder_4", "elbow_5" (of shoulder 3), "elbow_6" (of shoulder 4), "hand_7" (of elbow 5),
/// "hand_8" (of elbow 6). The numbers are the README's joint numbers. Which side is left is
/// not documented, so the names do not claim it; body_model's "hhi" mapping takes side 3 as
/// the left (see there for the evidence).
const std::vector<std::string>& joint_names();

/// The four actions: folder name and annotation letter.
struct Action {
  std::string_view folder;  ///< "shaking", "waving", "rocket", "parachute"
  char letter;              ///< 's', 'w', 'r', 'p'
};
const std::array<Action, 4>& actions();

/// One line of annotation.txt: `action pair rec start stop leader`.
struct Annotation {
  std::string action;  ///< folder name, e.g. "shaking"
  int pair = 0;
  int recording = 0;
  Eigen::Index start_frame = 0;  ///< first frame of the interaction
  Eigen::Index stop_frame = 0;   ///< last frame of the interaction
  int leader_user = 1;           ///< 1 or 2: the user who starts (person A)
};
/// Parses annotation.txt text. Throws ParseError (source, line) for a malformed line: not six
/// fields, an unknown action letter, a leader other than 0/1, start > stop.
std::vector<Annotation> parse_annotations(std::string_view text, const std::string& source_name);
std::vector<Annotation> read_annotations(const std::filesystem::path& path);

/// One recording: the files of its two users and, where annotation.txt has it, its line.
struct Recording {
  std::string action;
  int pair = 0;
  int recording = 0;
  std::array<std::filesystem::path, 2> user_files;  ///< user 1, user 2
  std::optional<Annotation> annotation;
  /// The leader (person A): the annotation's, else user 1 (pair 0 has no annotation).
  int leader_user() const { return annotation ? annotation->leader_user : 1; }
};
/// Every recording under `root` (the hhi folder): each action folder's
/// pair_P_rec_R_user_{1,2}.txt, sorted by action (actions() order), pair, recording, joined
/// with root/annotation.txt when it exists. Throws IoError when root is not a folder and
/// ParseError for a user-1 file whose user-2 partner is missing.
std::vector<Recording> list_recordings(const std::filesystem::path& root);

/// Reads one user's file with the "dt n xyz*" spec and joint_names().
MotionClip read_user(const std::filesystem::path& path, const ReadOptions& options,
                     std::vector<std::string>& warnings);

/// A recording as a pair: a = the leader, b = the other user.
struct Pair {
  MotionClip a;
  MotionClip b;
  int leader_user = 1;
};
/// Reads both users. The two files should have the same frame count; when they do not
/// (lenient mode dropped a cut last line of one), options.lenient truncates both to the
/// shorter with a warning, and strict mode throws DimensionError. A recording without an
/// annotation takes user 1 as leader, with a note in `warnings`.
Pair read_pair(const Recording& recording, const ReadOptions& options,
               std::vector<std::string>& warnings);

}  // namespace duet::hhi
