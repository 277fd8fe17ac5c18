#include "rest_cycle.h"

namespace sss::load {

RestCycle::RestCycle(Mode mode, uint32_t stillSamples, uint32_t seed)
    : mode_(mode), stillSamples_(stillSamples), random_(seed) {
  figures_.stillSamples = stillSamples;
  if (mode_ == Mode::Measure) {
    phase_ = Phase::Drag;
    dragLeft_ = kDragUpdates;
  }
}

RestCycle::Send RestCycle::onTick(Clock::time_point now) {
  switch (phase_) {
    case Phase::Drag:
      return Send::DragUpdate;
    case Phase::ProbeDue:
      return now >= probeAt_ ? Send::LoneUpdate : Send::Nothing;
    default:
      // A refining viewer under a saturated renderer may wait for ever, by design; a measuring
      // one gives up on a cycle whose frames never come and starts the next.
      if (mode_ == Mode::Measure && now - phaseSince_ > kGiveUpAfter) {
        ++figures_.timeouts;
        nextCycle(now);
      }
      return Send::Nothing;
  }
}

void RestCycle::sent(Send what, uint32_t seq, Clock::time_point now) {
  if (what == Send::Nothing) return;
  if (what == Send::DragUpdate) {
    if (--dragLeft_ > 0) return;
    stateSeq_ = seq;
    stateSentAt_ = now;
    recordConverge_ = true;
    await(refiningCycle_ ? Phase::AwaitRefinement : Phase::AwaitConverged, now);
    return;
  }
  stateSeq_ = seq;
  stateSentAt_ = now;
  recordConverge_ = false;
  await(probe_ == Probe::Restart ? Phase::AwaitConverged : Phase::AwaitProbeFrame, now);
}

void RestCycle::onFrame(const server::FrameHeader& h, Clock::time_point now) {
  if (h.refinement()) ++figures_.refinementFrames;
  if (h.seq < stateSeq_ || phase_ == Phase::Drag) return;  // an older state's, or mid-drag
  const bool converged = h.samples >= stillSamples_;
  switch (phase_) {
    case Phase::AwaitProbeFrame:
      (probe_ == Probe::Refining ? figures_.refiningUpdateMs : figures_.idleUpdateMs)
          .push_back(ms(now - stateSentAt_));
      // What the update's own frame cost: the latency to compare with.
      figures_.stillRenderMs.push_back(h.renderMs);
      figures_.stillEncodeMs.push_back(h.encodeMs);
      await(Phase::AwaitConverged, now);
      if (converged) onFrame(h, now);  // still_samples 1: this frame is the converged one
      return;
    case Phase::AwaitRefinement:
      if (converged) break;  // nothing left to interrupt (still_samples 1 or 2)
      if (h.refinement()) {
        // A random moment while the refined frames come: on average half a sample in flight.
        std::uniform_real_distribution<double> delayMs(0.0, 2.0 * std::max(1.0f, h.renderMs));
        probe_ = Probe::Refining;
        probeAt_ = now + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double, std::milli>(delayMs(random_)));
        await(Phase::ProbeDue, now);
      }
      return;
    case Phase::ProbeDue:
      // Converged before the probe while refining went out: it would measure an idle view.
      if (converged && probe_ == Probe::Refining) nextCycle(now);
      return;
    case Phase::AwaitConverged:
      if (converged) break;
      return;
    case Phase::Drag:
      return;
  }
  // Converged.
  if (mode_ == Mode::Refine) {
    probe_ = Probe::Restart;  // rest on a new view at once: keep refining
    probeAt_ = now;
    await(Phase::ProbeDue, now);
    return;
  }
  if (recordConverge_) figures_.convergeMs.push_back(ms(now - stateSentAt_));
  if (recordConverge_ && !refiningCycle_) {
    probe_ = Probe::Idle;
    probeAt_ = now + kIdleProbeAfter;
    await(Phase::ProbeDue, now);
    return;
  }
  nextCycle(now);
}

void RestCycle::nextCycle(Clock::time_point now) {
  ++figures_.cycles;
  refiningCycle_ = !refiningCycle_;
  dragLeft_ = kDragUpdates;
  await(Phase::Drag, now);
}

void RestCycle::await(Phase phase, Clock::time_point now) {
  phase_ = phase;
  phaseSince_ = now;
}

}  // namespace sss::load
