// EstopGate: berth_mppi's side of the emergency stop (berth/common/estop.hpp). The control loop
// asks it at every control step; while /estop is engaged the node answers the step with zero
// thrust (mode IDLE) instead of running the controller — it keeps answering, so a lockstep
// simulator counts no missed deadline — and once released the controller resumes from the
// actual thrust (Controller::resume: no stale warm start). The transitions are logged once each,
// at the control step that sees them (WARN engaged, INFO released), and reported on
// /diagnostics as the status "berth_mppi: estop".
#pragma once

#include "berth/common/diagnostics.hpp"
#include "berth/common/estop.hpp"
#include "berth/core/log.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace berth::mppi_node {

class EstopGate {
 public:
  EstopGate(dds::Participant& p, dds::Diagnostics& diag, std::string node)
      : diag_(diag), node_(std::move(node)) {
    report(false);
    sub_ = std::make_unique<dds::EstopSubscription>(p, [this](bool engaged) { report(engaged); });
  }

  enum class Step {
    kRun,      ///< released: run the controller
    kResume,   ///< the first step after a release: resume the controller, then run it
    kStopped,  ///< engaged: answer zero thrust
  };

  /// The control step at sim time t.
  Step at(double t) {
    const bool engaged = sub_->engaged();
    if (engaged == stopped_) return engaged ? Step::kStopped : Step::kRun;
    stopped_ = engaged;
    if (engaged) {
      since_ = t;
      dds::logLine(node_, "WARN",
                   "e-stop engaged at t = " + formatFixed(t, 2) +
                       " s (/estop: true): answering every control step with zero thrust until /estop is false");
      return Step::kStopped;
    }
    dds::logLine(node_, "INFO",
                 "e-stop released at t = " + formatFixed(t, 2) + " s after " + formatFixed(t - since_, 2) +
                     " s: control resumes from the actual thrust (warm start reset)");
    return Step::kResume;
  }

  ~EstopGate() { sub_.reset(); }  // the subscription (its callback uses diag_) goes first
  EstopGate(const EstopGate&) = delete;
  EstopGate& operator=(const EstopGate&) = delete;

 private:
  /// DDS thread (or the constructor): the state on /diagnostics.
  void report(bool engaged) {
    if (engaged) ++engagements_;
    diag_.setStatus("estop", engaged ? dds::diag_level::kWarn : dds::diag_level::kOk,
                    engaged ? "engaged: zero thrust on /cmd_thrust" : "released",
                    {{"engaged", engaged ? "true" : "false"}, {"engagements", std::to_string(engagements_)}});
  }

  dds::Diagnostics& diag_;
  std::string node_;
  bool stopped_ = false;  ///< the state the control loop last acted on
  double since_ = 0.0;
  std::uint64_t engagements_ = 0;  ///< report() only (the constructor, then the subscription's lock)
  std::unique_ptr<dds::EstopSubscription> sub_;
};

}  // namespace berth::mppi_node
