#include "duet/decode/state_decoder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "duet/io/error.hpp"
#include "duet/model/hmm_kernels.hpp"
#include "duet/model/log_space.hpp"

namespace duet {

DecoderKind parse_decoder_kind(const std::string& name) {
  if (name == "standard") return DecoderKind::Standard;
  if (name == "windowed") return DecoderKind::Windowed;
  if (name == "online") return DecoderKind::Online;
  throw InvalidArgument(
      fmt::format("unknown decoder '{}': expected standard, windowed or online", name));
}

WindowStart parse_window_start(const std::string& name) {
  if (name == "middle") return WindowStart::Middle;
  if (name == "prior") return WindowStart::ModelPrior;
  throw InvalidArgument(fmt::format("unknown window start '{}': expected prior or middle", name));
}

std::string to_string(WindowStart start) {
  return start == WindowStart::Middle ? "middle" : "prior";
}

std::string to_string(DecoderKind kind) {
  switch (kind) {
    case DecoderKind::Standard:
      return "standard";
    case DecoderKind::Windowed:
      return "windowed";
    case DecoderKind::Online:
      return "online";
  }
  return "?";
}

std::vector<std::string> DecoderOptions::problems() const {
  std::vector<std::string> p;
  if (window < 2)
    p.push_back(fmt::format(
        "window T must be at least 2 (the kept state is the window's second), got {}", window));
  if (latency_cap && *latency_cap < 0)
    p.push_back(fmt::format("latency cap must be ≥ 0 frames, got {}", *latency_cap));
  return p;
}

void DecoderOptions::validate() const { throw_problems("invalid decoder options", problems()); }

namespace {

void check_row(const Eigen::Ref<const Eigen::VectorXd>& row, Eigen::Index states,
               Eigen::Index frame) {
  if (row.size() != states)
    throw DimensionError(fmt::format("log-emissions of frame {}: values per frame", frame), states,
                         row.size());
  for (Eigen::Index j = 0; j < row.size(); ++j)
    if (std::isnan(row(j)) || row(j) == std::numeric_limits<double>::infinity())
      throw NumericalError(
          fmt::format("log-emission of frame {} under state {} is {} (the input frame holds NaN "
                      "or is not finite)",
                      frame, j, row(j)));
}

// Keeps the shared model and the frame count; each decoder adds its own state.
class DecoderBase : public StateDecoder {
 public:
  DecoderBase(const Eigen::Ref<const Eigen::VectorXd>& log_initial,
              const Eigen::Ref<const Eigen::MatrixXd>& log_transition)
      : log_initial_(log_initial), log_transition_(log_transition) {}
  Eigen::Index frames_pushed() const override { return pushed_; }

 protected:
  void begin_push(const Eigen::Ref<const Eigen::VectorXd>& row) {
    if (finished_) throw InvalidArgument("decoder: push after finish");
    check_row(row, states(), pushed_);
  }
  void begin_finish() {
    if (finished_) throw InvalidArgument("decoder: finish called twice");
    finished_ = true;
  }
  Eigen::Index states() const { return log_initial_.size(); }

  Eigen::VectorXd log_initial_;
  Eigen::MatrixXd log_transition_;
  Eigen::Index pushed_ = 0;
  bool finished_ = false;
};

// Offline Viterbi: everything is decided at the end, from the whole input.
class StandardDecoder final : public DecoderBase {
 public:
  using DecoderBase::DecoderBase;
  void push(const Eigen::Ref<const Eigen::VectorXd>& row, std::vector<DecodedState>& out) override {
    (void)out;
    begin_push(row);
    rows_.push_back(row);
    ++pushed_;
  }
  void finish(std::vector<DecodedState>& out) override {
    begin_finish();
    if (rows_.empty()) return;
    Eigen::MatrixXd log_b(static_cast<Eigen::Index>(rows_.size()), states());
    for (std::size_t t = 0; t < rows_.size(); ++t)
      log_b.row(static_cast<Eigen::Index>(t)) = rows_[t].transpose();
    rows_.clear();
    const ViterbiPath path = viterbi(log_initial_, log_transition_, log_b);
    if (path.log_score == kLogZero)
      throw NumericalError("standard decoder: no state path has non-zero probability");
    for (Eigen::Index t = 0; t < log_b.rows(); ++t)
      out.push_back({t, path.states(t), pushed_ - 1 - t});
  }

 private:
  std::vector<Eigen::VectorXd> rows_;
};

// The thesis's windowed Viterbi: frame k's state is the second of the best path over frames
// k−1 … k+T−2 whose first state is pinned to frame k−1's decision.
class WindowedDecoder final : public DecoderBase {
 public:
  WindowedDecoder(const DecoderOptions& options, const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                  const Eigen::Ref<const Eigen::MatrixXd>& log_a)
      : DecoderBase(log_pi, log_a), window_(options.window), start_(options.window_start) {}

  void push(const Eigen::Ref<const Eigen::VectorXd>& row, std::vector<DecodedState>& out) override {
    begin_push(row);
    rows_.push_back(row);
    ++pushed_;
    decide_ready(out, false);
  }
  void finish(std::vector<DecodedState>& out) override {
    begin_finish();
    decide_ready(out, true);
  }

 private:
  // rows_ holds frames [first_row_, pushed_); decided_ frames are done.
  void decide_ready(std::vector<DecodedState>& out, bool at_end) {
    const Eigen::Index n = states();
    const Eigen::Index last = pushed_ - 1;
    if (decided_ == 0 && pushed_ > 0) {
      if (start_ == WindowStart::Middle) {
        previous_ = static_cast<int>((n - 1) / 2);
        out.push_back({0, previous_, last});
        decided_ = 1;
      } else if (at_end || last >= window_ - 1) {
        const Eigen::Index end = std::min<Eigen::Index>(window_ - 1, last);
        previous_ = window_path(0, end, log_initial_)(0);
        out.push_back({0, previous_, last});
        decided_ = 1;
      }
    }
    while (decided_ >= 1 && decided_ <= last && (at_end || decided_ + window_ - 2 <= last)) {
      const Eigen::Index k = decided_;
      const Eigen::Index end = std::min<Eigen::Index>(k + window_ - 2, last);
      Eigen::VectorXd pinned = Eigen::VectorXd::Constant(n, kLogZero);
      pinned(previous_) = 0.0;
      previous_ = window_path(k - 1, end, pinned)(1);
      out.push_back({k, previous_, last - k});
      ++decided_;
      // Frame k−1 is needed by no later window.
      while (first_row_ < decided_ - 1) {
        rows_.pop_front();
        ++first_row_;
      }
    }
  }

  Eigen::VectorXi window_path(Eigen::Index first, Eigen::Index last,
                              const Eigen::Ref<const Eigen::VectorXd>& log_pi) {
    const Eigen::Index length = last - first + 1;
    window_b_.resize(length, states());
    for (Eigen::Index t = 0; t < length; ++t)
      window_b_.row(t) = rows_[static_cast<std::size_t>(first + t - first_row_)].transpose();
    const ViterbiPath path = viterbi(log_pi, log_transition_, window_b_);
    if (path.log_score == kLogZero)
      throw NumericalError(fmt::format(
          "windowed decoder: no state path through frames {}…{} has non-zero probability", first,
          last));
    return path.states;
  }

  int window_;
  WindowStart start_;
  std::deque<Eigen::VectorXd> rows_;
  Eigen::Index first_row_ = 0;
  Eigen::Index decided_ = 0;
  int previous_ = 0;
  Eigen::MatrixXd window_b_;
};

// Exact online Viterbi: δ runs causally; frame s is emitted once the back-pointer chains of all
// surviving states (δ > −∞) meet at s, so every emitted state lies on the offline Viterbi path.
class OnlineDecoder final : public DecoderBase {
 public:
  OnlineDecoder(const DecoderOptions& options, const Eigen::Ref<const Eigen::VectorXd>& log_pi,
                const Eigen::Ref<const Eigen::MatrixXd>& log_a)
      : DecoderBase(log_pi, log_a), cap_(options.latency_cap) {
    const Eigen::Index n = states();
    delta_.resize(n);
    next_delta_.resize(n);
    marks_.assign(static_cast<std::size_t>(n), 0);
  }

  void push(const Eigen::Ref<const Eigen::VectorXd>& row, std::vector<DecodedState>& out) override {
    begin_push(row);
    const Eigen::Index n = states();
    if (pushed_ == 0) {
      delta_ = log_initial_ + row;
    } else {
      Eigen::VectorXi pointers(n);
      viterbi_step(delta_, log_transition_, row, next_delta_, pointers);
      delta_.swap(next_delta_);
      // ψ of this frame is needed only while its predecessor is undecided.
      if (pushed_ - 1 >= undecided_) pointers_.push_back(std::move(pointers));
    }
    ++pushed_;
    if (delta_.maxCoeff() == kLogZero)
      throw NumericalError(fmt::format(
          "online decoder: frame {} has zero probability on every state path", pushed_ - 1));
    emit_coalesced(out);
    while (cap_ && (pushed_ - 1) - undecided_ >= *cap_ && undecided_ < pushed_) {
      force_oldest(out);
      emit_coalesced(out);
    }
  }

  void finish(std::vector<DecodedState>& out) override {
    begin_finish();
    if (pushed_ == 0 || undecided_ >= pushed_) return;
    Eigen::Index best = 0;
    delta_.maxCoeff(&best);
    emit_chain(static_cast<int>(best), pushed_ - 1, out);
  }

 private:
  // pointers_[k] is ψ of frame undecided_ + 1 + k: the state at that frame's predecessor.
  const Eigen::VectorXi& psi(Eigen::Index frame) const {
    return pointers_[static_cast<std::size_t>(frame - undecided_ - 1)];
  }

  // Walks the surviving states back until they meet; everything at and before the meeting
  // frame is decided.
  void emit_coalesced(std::vector<DecodedState>& out) {
    const Eigen::Index n = states();
    current_.clear();
    for (Eigen::Index j = 0; j < n; ++j)
      if (delta_(j) != kLogZero) current_.push_back(static_cast<int>(j));
    Eigen::Index frame = pushed_ - 1;
    while (current_.size() > 1 && frame > undecided_) {
      previous_.clear();
      for (int j : current_) {
        const int i = psi(frame)(j);
        if (!marks_[static_cast<std::size_t>(i)]) {
          marks_[static_cast<std::size_t>(i)] = 1;
          previous_.push_back(i);
        }
      }
      for (int i : previous_) marks_[static_cast<std::size_t>(i)] = 0;
      current_.swap(previous_);
      --frame;
    }
    if (current_.size() == 1) emit_chain(current_.front(), frame, out);
  }

  // Emits frames undecided_ … frame, `state` being the one at `frame`, then drops their pointers.
  void emit_chain(int state, Eigen::Index frame, std::vector<DecodedState>& out) {
    chain_.resize(static_cast<std::size_t>(frame - undecided_ + 1));
    for (Eigen::Index f = frame; f >= undecided_; --f) {
      chain_[static_cast<std::size_t>(f - undecided_)] = state;
      if (f > undecided_) state = psi(f)(state);
    }
    for (Eigen::Index f = undecided_; f <= frame; ++f)
      out.push_back({f, chain_[static_cast<std::size_t>(f - undecided_)], pushed_ - 1 - f});
    const Eigen::Index drop = frame + 1 - undecided_;
    for (Eigen::Index k = 0; k < drop && !pointers_.empty(); ++k) pointers_.pop_front();
    undecided_ = frame + 1;
  }

  // The latency cap: the oldest undecided frame takes the state on the best current path, and
  // states whose chains disagree there are pruned so later decisions cannot contradict it.
  void force_oldest(std::vector<DecodedState>& out) {
    const Eigen::Index n = states();
    const Eigen::Index now = pushed_ - 1;
    Eigen::VectorXi ancestor(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      int state = static_cast<int>(j);
      for (Eigen::Index f = now; f > undecided_; --f) state = psi(f)(state);
      ancestor(j) = state;
    }
    Eigen::Index best = 0;
    delta_.maxCoeff(&best);
    const int kept = ancestor(best);
    for (Eigen::Index j = 0; j < n; ++j)
      if (ancestor(j) != kept) delta_(j) = kLogZero;
    out.push_back({undecided_, kept, now - undecided_});
    if (!pointers_.empty()) pointers_.pop_front();
    ++undecided_;
  }

  std::optional<int> cap_;
  Eigen::VectorXd delta_, next_delta_;
  std::deque<Eigen::VectorXi> pointers_;
  Eigen::Index undecided_ = 0;
  std::vector<int> current_, previous_, chain_;
  std::vector<char> marks_;
};

}  // namespace

std::unique_ptr<StateDecoder> make_decoder(
    const DecoderOptions& options, const Eigen::Ref<const Eigen::VectorXd>& log_initial,
    const Eigen::Ref<const Eigen::MatrixXd>& log_transition) {
  options.validate();
  const Eigen::Index n = log_initial.size();
  if (n == 0) throw DimensionError("decoder: number of states", 1, 0);
  if (log_transition.rows() != n || log_transition.cols() != n)
    throw DimensionError(
        "decoder: transition matrix rows and columns (= states)", n,
        log_transition.rows() != n ? log_transition.rows() : log_transition.cols());
  switch (options.kind) {
    case DecoderKind::Standard:
      return std::make_unique<StandardDecoder>(log_initial, log_transition);
    case DecoderKind::Windowed:
      return std::make_unique<WindowedDecoder>(options, log_initial, log_transition);
    case DecoderKind::Online:
      return std::make_unique<OnlineDecoder>(options, log_initial, log_transition);
  }
  throw InvalidArgument("unknown decoder kind");
}

std::vector<DecodedState> decode_all(const DecoderOptions& options,
                                     const Eigen::Ref<const Eigen::VectorXd>& log_initial,
                                     const Eigen::Ref<const Eigen::MatrixXd>& log_transition,
                                     const Eigen::Ref<const Eigen::MatrixXd>& log_emissions) {
  auto decoder = make_decoder(options, log_initial, log_transition);
  std::vector<DecodedState> out;
  out.reserve(static_cast<std::size_t>(log_emissions.rows()));
  for (Eigen::Index t = 0; t < log_emissions.rows(); ++t)
    decoder->push(log_emissions.row(t).transpose(), out);
  decoder->finish(out);
  return out;
}

}  // namespace duet
