#include "dentibot/firmware/sim_fault_injector.h"

namespace dentibot::firmware {

TaskStall executiveOverrunStall(int channel) {
  switch (((channel % 6) + 6) % 6) {
    case 0: return {1, 15'000'000};
    case 1: return {1, 35'000'000};
    case 2: return {1, 60'000'000};
    case 3: return {1, 150'000'000};
    case 4: return {100, 15'000'000};
    default: return {100, 5'000'000};
  }
}

int faultChannelCount(FaultClass fault) {
  return fault == FaultClass::kCanalObstruction ? kObstructionRampCount : 6;
}

double obstructionRamp(int channel) {
  constexpr double kRamps[kObstructionRampCount] = {0.05, 0.10, 0.12, 0.15,
                                                    0.20, 0.23, 0.30, 0.40};  // mN*m per ms = N*m/s
  return kRamps[((channel % kObstructionRampCount) + kObstructionRampCount) % kObstructionRampCount];
}

double fractureLoad(int channel) {
  constexpr double kLoads[6] = {0.5, 1.0, 1.5, 2.0, 2.5, 3.0};  // mN*m
  return kLoads[((channel % 6) + 6) % 6] * 1e-3;
}

void SimFaultInjector::apply(sim::Plant& plant, TaskStall& stall, bool frozen) {
  if (cfg_.open_pot_at >= 0 && plant.time() >= cfg_.open_pot_at) plant.adc().setOpenChannel(cfg_.open_pot_channel);
  if (cfg_.fault.fault != FaultClass::kNone && !done_ && plant.time() >= cfg_.fault.at) {
    done_ = true;
    const int ch = cfg_.fault.channel;
    switch (cfg_.fault.fault) {
      case FaultClass::kNone: break;
      case FaultClass::kPotOpen: plant.adc().setOpenChannel(ch); break;
      case FaultClass::kPotStuck: plant.adc().setStuckChannel(ch); break;
      case FaultClass::kPotSpike: plant.adc().addSpike(ch, 200, 20); break;
      case FaultClass::kArmErrorReply: plant.meca().injectError(plant.time()); break;
      case FaultClass::kArmDisconnect: plant.armLink().disconnect(); break;
      case FaultClass::kArmStall: plant.meca().setMonitoringPaused(true); break;
      case FaultClass::kAtiBusDrop: plant.setCanDropToHost(true); break;
      case FaultClass::kAtiStatusError: plant.atiBoard().setStatusWord(0x8001); break;
      case FaultClass::kArmNanRecord: plant.meca().setCorruptJointRecords(true); break;
      case FaultClass::kExecutiveOverrun: stall = executiveOverrunStall(ch); break;
      case FaultClass::kCanalObstruction:
        plant.addObstruction(cfg_.fault.obstruction_rate > 0.0 ? cfg_.fault.obstruction_rate : obstructionRamp(ch), 30e-3);
        break;
      case FaultClass::kFileFracture: plant.armFracture(fractureLoad(ch)); break;
      case FaultClass::kPatientJerk: {
        control::Vec3 v = control::Vec3::Zero();
        v[ch % 3] = 10e-3;
        plant.addPatientJerk(plant.time(), v, 0.5);
        break;
      }
    }
  }
  if (cfg_.ledge_at >= 0 && !ledge_done_ && plant.time() >= cfg_.ledge_at && plant.fileSpeed() > 1.0 &&
      plant.shaping().lastTipDepth() > 0.0) {
    ledge_done_ = true;
    plant.formLedge();
  }
  if (cfg_.arm_error_at >= 0 && plant.time() >= cfg_.arm_error_at && !plant.meca().inError() && !frozen) {
    plant.meca().injectError(plant.time());
  }
}

}  // namespace dentibot::firmware
