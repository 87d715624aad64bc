// Private to the model stage: forward–backward on several sequences in lock step, so that each
// read of the transition matrix serves all of them (Baum–Welch's E-step; SPEC §4 "HMM"). Each
// sequence's results are bit-identical to forward_backward on it alone (hmm_kernels.hpp), so
// how sequences are grouped — and so the thread count — never changes a result.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "duet/model/hmm_kernels.hpp"

namespace duet::detail {

/// One sequence of a batch: its log-emissions (T × n, rows are frames), where its posteriors γ
/// go (T × n, e.g. its rows of a matrix stacking every sequence) and the rest of its result
/// (result->gamma is left empty).
struct ForwardBackwardTask {
  Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>> log_B;
  Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>> gamma;
  ForwardBackwardResult* result;
};

/// forward_backward on every task with the same π and A. `workspaces` grows to one a task and
/// is reused across calls. Throws as forward_backward does, for the first impossible task.
void forward_backward_batch(const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                            const Eigen::Ref<const Eigen::MatrixXd>& log_A, bool transition_counts,
                            std::span<const ForwardBackwardTask> tasks,
                            std::vector<ForwardBackwardWorkspace>& workspaces);

}  // namespace duet::detail
