// CycleCore over the real firmware::Controller.
#pragma once

#include "vigil/firmware/controller.hpp"
#include "vigil/sim/loop.hpp"

namespace vigil::sim {

class FirmwareCore final : public CycleCore {
 public:
  explicit FirmwareCore(const firmware::ControllerConfig& cfg) noexcept : controller_(cfg) {}
  void step(const firmware::StepInput& in, firmware::StepOutput& out) noexcept override {
    controller_.step(in, out);
  }
  firmware::Controller& controller() noexcept { return controller_; }

 private:
  firmware::Controller controller_;
};

}  // namespace vigil::sim
