// One-dimensional grey-scale morphology with a flat structuring element (thesis §7.2,
// Fig. 7.5): erosion, dilation, opening and the top-hat f − opening(f) that picks out peaks
// narrower than the element from the error-difference curve.
#pragma once

#include <Eigen/Core>

namespace duet {

// Conventions of every function below. The element is flat and `length` L samples long
// (1 ≤ L ≤ f.size()); its origin is at offset a = (L − 1) / 2 (integer division), so erosion
// at t takes the minimum of f over [t − a, t − a + L − 1] and dilation the maximum over the
// reflected window [t − (L − 1 − a), t + a]. Samples outside the curve do not take part (the
// curve is padded with +∞ for erosion and −∞ for dilation), so windows that reach past an end
// are shorter there. With the reflected element, opening = dilation ∘ erosion is the maximum,
// over the windows (so clipped) that contain t, of the window's minimum: it is anti-extensive
// (opening ≤ f), idempotent, and removes every peak narrower than L that has samples on both
// sides; a bump touching an end of the curve may survive it (it is no peak between two sides).
// Throws InvalidArgument for L < 1 or L > f.size(), NumericalError for a non-finite sample
// (naming it).

/// ε_L f: running minimum. Van Herk / Gil–Werman: O(n) independent of L (3 comparisons a sample).
Eigen::VectorXd erode(const Eigen::Ref<const Eigen::VectorXd>& f, int length);
/// δ_L f: running maximum over the reflected element, O(n).
Eigen::VectorXd dilate(const Eigen::Ref<const Eigen::VectorXd>& f, int length);
/// γ_L f = δ_L(ε_L f).
Eigen::VectorXd opening(const Eigen::Ref<const Eigen::VectorXd>& f, int length);
/// f − γ_L f (≥ 0): the white top-hat.
Eigen::VectorXd top_hat(const Eigen::Ref<const Eigen::VectorXd>& f, int length);

/// Straightforward O(n L) versions with the same conventions: the baseline of the benchmark and
/// an independent check of the fast ones in the tests.
namespace naive {
Eigen::VectorXd erode(const Eigen::Ref<const Eigen::VectorXd>& f, int length);
Eigen::VectorXd dilate(const Eigen::Ref<const Eigen::VectorXd>& f, int length);
}  // namespace naive

}  // namespace duet
