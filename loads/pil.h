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
#include <deque>
#include <string>

#include "control/flight_controller.h"
#include "firmware/backends/lockstep/lockstep.h"

namespace stewie::loads {

/// Where the image is: $STEWIE_PIL_ELF, else the build's (firmware/m7/stewie_fw_pil.elf).
std::string pil_image_path();

class PilLink {
 public:
  /// Starts QEMU on the image and configures the firmware. Throws std::runtime_error with what
  /// to do when QEMU or the image is missing, fails to start, or speaks another protocol.
  explicit PilLink(const control::ControllerConfig& config, const std::string& image = pil_image_path());
  ~PilLink();  ///< quits QEMU (kills it if it does not go), removes the folder
  PilLink(const PilLink&) = delete;
  PilLink& operator=(const PilLink&) = delete;

  /// Queues a request (never waits for its reply).
  void send(const firmware::lockstep::Request& request);
  /// Waits for every reply still owed and returns the last one; each one's control step cost
  /// goes to `on_reply` order by order (may be empty). Throws std::runtime_error when QEMU
  /// stops answering (it exited, or nothing came for 60 s), with QEMU's own output.
  template <typename F>
  const firmware::lockstep::Reply& drain(F on_reply) {
    while (pending_ > 0) {
      receive_one();
      on_reply(last_);
    }
    return last_;
  }
  long pending() const { return pending_; }
  double wall_s() const { return wall_s_; }  ///< time spent waiting for QEMU

 private:
  void receive_one();
  [[noreturn]] void fail(const std::string& why);
  std::string qemu_output() const;

  std::string dir_;
  int to_fd_ = -1, from_fd_ = -1;
  pid_t pid_ = -1;
  long pending_ = 0;
  firmware::lockstep::Reply last_;
  double wall_s_ = 0.0;
};

}  // namespace stewie::loads
