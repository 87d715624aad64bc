// The model objects of the Python module and the one call that trains a dual model, shared by
// DualModel.fit and evaluate_response.
#pragma once

#include <optional>

#include "bindings.hpp"
#include "duet/model/dual_hmm.hpp"
#include "duet/model/motion_model.hpp"

namespace duet::python {

struct PyGaussianHmm {
  MotionModel model;
  BaumWelchReport report;  ///< of the fit that made it (empty for a loaded model)
};

struct PyDualModel {
  DualHmm model;
  DualHmmReport report;
  bool trained = false;  ///< fitted in this process (report set), not loaded
};

/// The dual model's training: the one place the automatic configuration choice of `duet train
/// dual` replaces DualHmm::train once the library has it. Releases the GIL.
PyDualModel train_dual(const std::vector<TrainingPair>& pairs, const DualHmmOptions& options);

/// The options of DualModel.fit's keywords (InvalidArgument listing every problem).
DualHmmOptions dual_options(int states, const std::string& frame, const std::string& covariance,
                            double energy, std::optional<int> dims, bool separate_eigenspaces,
                            int heading_frames, double transition_floor, int iterations,
                            double tolerance, std::uint64_t seed, py::object progress);

/// Pairs argument to library pairs (NaN refused, naming the pair).
std::vector<TrainingPair> training_pairs(py::handle pairs, const std::string& arg);

}  // namespace duet::python
