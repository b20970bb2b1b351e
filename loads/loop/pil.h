#pragma once
// Processor in the loop: the firmware's Cortex-M7 image (firmware/backends/qemu_mps2_an500/
// pil_main.cpp) running under QEMU's mps2-an500, in lockstep with the simulator. The requests
// and replies are firmware/backends/lockstep's, sent as bytes through two FIFOs in a private
// temporary folder, which the image opens with semihosting:
//
//   simulator --Request (1 ms tick: IMU registers, faults)--> to_target   --> QEMU: Target::handle
//   simulator <--Reply (pulses, output, counters, instructions)-- from_target <--
//
// QEMU runs with -icount shift=0,sleep=off: the guest's time is its instruction count, so the
// run is deterministic and its cost per control step is exact to a SysTick count (40
// instructions). Requests are pipelined: send() never waits, and receive() takes the replies in
// order when the simulator needs them (each servo frame), so QEMU and the plant overlap.

#include <sys/types.h>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "control/flight_controller.h"
#include "firmware/backends/lockstep/lockstep.h"

namespace stewie::loads {

/// Where the image is: $STEWIE_PIL_ELF, else where the build put it relative to the running
/// binary's folder (firmware/m7/stewie_fw_pil.elf beside build/stewie).
std::string pil_image_path();

class PilLink {
 public:
  /// Starts QEMU on the image and configures the firmware. Throws std::runtime_error with what
  /// to do when QEMU or the image is missing, fails to start, or speaks another protocol.
  explicit PilLink(const control::ControllerConfig& config, const std::string& image = pil_image_path());
  ~PilLink();  ///< quits QEMU (kills it if it does not go), removes the folder
  PilLink(const PilLink&) = delete;
  PilLink& operator=(const PilLink&) = delete;

  /// Queues a request (waits only while the pipe is full).
  void send(const firmware::lockstep::Request& request);
  /// Waits for every reply still owed and returns the last one; each one goes to `on_reply`,
  /// in order. Throws std::runtime_error when QEMU stops answering (it exited, or nothing came
  /// for 60 s), with QEMU's own output. After a failure the link is dead: QEMU is gone, and
  /// every later send() or drain() throws the same error at once.
  template <typename F>
  const firmware::lockstep::Reply& drain(F on_reply) {
    if (!failure_.empty()) throw std::runtime_error(failure_);
    while (pending_ > 0) {
      receive_one();
      on_reply(last_);
    }
    return last_;
  }
  long pending() const { return pending_; }
  /// Time the simulator spent blocked on the link (waiting for replies, or for room in the
  /// pipe). QEMU's work while the simulator computes is not in it.
  double wall_s() const { return wall_s_; }

 private:
  void start(const control::ControllerConfig& config, const std::string& image);
  void write_bytes(const void* data, std::size_t n);
  void receive_one();
  /// Records the failure (QEMU's exit and output appended), stops QEMU, and throws.
  [[noreturn]] void fail(const std::string& why);
  void stop_qemu();
  void remove_folder();
  std::string qemu_output() const;

  std::string dir_;
  int to_fd_ = -1, from_fd_ = -1;
  pid_t pid_ = -1;
  long pending_ = 0;
  firmware::lockstep::Reply last_;
  double wall_s_ = 0.0;
  std::string failure_;
};

}  // namespace stewie::loads
