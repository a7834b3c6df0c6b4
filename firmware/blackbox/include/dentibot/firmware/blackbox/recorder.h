// The black box's tap on the controller core: each HAL device the core
// sees is wrapped so that every call's result (and every command) lands in
// the tick's TickRecord, and the executive interface is wrapped so that the
// clock readings and the timing report land there too. At the end of each
// tick the record is pushed into the black box's sink (a lock-free ring,
// blackbox_writer.h): the loop never waits for the disk.
//
// The wrappers forward every call unchanged, so a run with the tap behaves
// exactly as one without it. No heap, no exceptions.
#pragma once

#include "dentibot/firmware/blackbox/tick_record.h"
#include "dentibot/firmware/controller_app.h"
#include "dentibot/hal/telemetry_sink.h"

namespace dentibot::firmware::blackbox {

class BlackBoxTap {
 public:
  // `recorder`: where finished ticks go, and whose dropped() the controller's
  // supervisor reads (nullptr: nothing recorded, nothing read).
  BlackBoxTap(const ControllerDevices& devices, hal::TelemetrySink* recorder);
  BlackBoxTap(const BlackBoxTap&) = delete;
  BlackBoxTap& operator=(const BlackBoxTap&) = delete;

  // The devices to build the ControllerApp with.
  ControllerDevices devices();

  void beginTick(std::uint64_t tick);
  void taskRun(TaskId task, std::int64_t now_ns) { rec_.task_now_ns[static_cast<std::size_t>(task)] = now_ns; }
  void endTick(const TimingFaults& faults);
  const TickRecord& current() const { return rec_; }

 private:
  class Arm final : public hal::ArmPort {
   public:
    Arm(hal::ArmPort& real, TickRecord& rec) : real_(real), rec_(rec) {}
    bool readJoints(hal::JointSample& s) override;
    bool commandJointVelocity(const std::array<double, 6>& qdot) override;
    bool stop() override;

   private:
    hal::ArmPort& real_;
    TickRecord& rec_;
  };
  class Pots final : public hal::StringPots {
   public:
    Pots(hal::StringPots& real, TickRecord& rec) : real_(real), rec_(rec) {}
    bool read(hal::StringLengthSample& s) override;

   private:
    hal::StringPots& real_;
    TickRecord& rec_;
  };
  class Wrench final : public hal::WrenchSensor {
   public:
    Wrench(hal::WrenchSensor& real, TickRecord& rec) : real_(real), rec_(rec) {}
    bool read(hal::WrenchSample& s) override;
    bool requestSample() override;

   private:
    hal::WrenchSensor& real_;
    TickRecord& rec_;
  };
  class Handpiece final : public hal::HandpieceMotor {
   public:
    Handpiece(hal::HandpieceMotor* real, TickRecord& rec) : real_(real), rec_(rec) {}
    bool command(const hal::HandpieceCommand& cmd) override;
    bool read(hal::HandpieceState& s) override;

   private:
    hal::HandpieceMotor* real_;
    TickRecord& rec_;
  };
  class Operator final : public hal::OperatorInput {
   public:
    Operator(hal::OperatorInput* real, TickRecord& rec) : real_(real), rec_(rec) {}
    bool poll(hal::OperatorInputSample& s) override;

   private:
    hal::OperatorInput* real_;
    TickRecord& rec_;
  };
  class Telemetry final : public hal::TelemetrySink {
   public:
    Telemetry(hal::TelemetrySink& real, TickRecord& rec) : real_(real), rec_(rec) {}
    bool push(const void* record, std::size_t size) override;
    std::uint64_t dropped() const override { return real_.dropped(); }

   private:
    hal::TelemetrySink& real_;
    TickRecord& rec_;
  };
  class Recorder final : public hal::TelemetrySink {
   public:
    Recorder(hal::TelemetrySink* real, TickRecord& rec) : real_(real), rec_(rec) {}
    bool push(const void*, std::size_t) override { return false; }  // the tap pushes, not the core
    std::uint64_t dropped() const override;

   private:
    hal::TelemetrySink* real_;
    TickRecord& rec_;
  };

  TickRecord rec_;
  ControllerDevices real_;
  hal::TelemetrySink* recorder_;
  Arm arm_;
  Pots pots_;
  Wrench wrench_;
  Handpiece handpiece_;
  Operator operator_;
  Telemetry telemetry_;
  Recorder recorder_health_;
};

// The executive's view of the core with the tap in between.
template <typename App>
struct RecordingApp {
  App& app;
  BlackBoxTap& tap;
  void runTask(TaskId task, std::uint64_t tick, std::int64_t now_ns) {
    if (task == TaskId::kSample) tap.beginTick(tick);
    tap.taskRun(task, now_ns);
    app.runTask(task, tick, now_ns);
  }
  void onTimingFaults(const TimingFaults& faults) {
    app.onTimingFaults(faults);
    tap.endTick(faults);
  }
  bool keepRunning() const { return app.keepRunning(); }
};

}  // namespace dentibot::firmware::blackbox
