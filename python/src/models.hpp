// The model objects of the Python module and the one call that trains a dual model, shared by
// DualModel.fit and evaluate_response.
#pragma once

#include <optional>

#include "bindings.hpp"
#include "duet/decode/evaluation.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/model/motion_model.hpp"

namespace duet::python {

struct PyGaussianHmm {
  MotionModel model;
  BaumWelchReport report;  ///< of the fit that made it (empty for a loaded model)
};

struct PyDualModel {
  DualHmm model;
  DualHmmReport report;  ///< of the final training on every pair
  bool trained = false;  ///< fitted in this process (report set), not loaded
};

/// The dual model's training, as `duet train dual` does it: the configuration chosen on the
/// pairs by inner validation (choose_response_model; `groups[i]` is pair i's group), what
/// `options` fixes kept. `progress` (None or progress(done, total)) and Ctrl-C are checked after
/// each inner training. Releases the GIL.
PyDualModel fit_dual(const std::vector<NamedPair>& pairs, const std::vector<int>& groups,
                     const ResponseChoiceOptions& options, py::object progress);

/// The keywords of DualModel.fit and evaluate_response (None: chosen) as the choice's options
/// (InvalidArgument listing every problem).
ResponseChoiceOptions choice_options(std::optional<int> states, std::optional<std::string> frame,
                                     std::optional<std::string> covariance,
                                     std::optional<double> energy, std::optional<int> dims,
                                     bool separate_eigenspaces, std::optional<int> heading_frames,
                                     double transition_floor, int iterations, double tolerance,
                                     std::uint64_t seed, std::optional<std::string> synthesis,
                                     std::optional<int> neighbours, std::optional<double> lag,
                                     const std::string& turned_copies, int threads);

/// The pairs of a pairs argument with their groups: read_hhi's dicts (with "pair") grouped by
/// pair of people, as `eval respond --hhi` does; anything else one group a pair, as
/// `train dual --pair` does.
std::vector<NamedPair> named_pairs(py::handle pairs, const std::string& arg,
                                   std::vector<int>& groups);

/// Pairs argument to library pairs (NaN refused, naming the pair).
std::vector<TrainingPair> training_pairs(py::handle pairs, const std::string& arg);

}  // namespace duet::python
