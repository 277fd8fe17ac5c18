// JPEG/PNG encoding on a small worker pool, so the render thread can start the next frame
// (for another session) while this one is compressed.
//
// The pixels are NOT copied: `rgba` points into a render target's readback memory, which stays
// valid because the render service does not render that target again until `done` has run.
// The queue needs no bound of its own: each client has at most one frame in flight, so it
// never holds more tasks than there are sessions plus queued HTTP renders.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "render_types.h"

namespace sss::server {

struct EncodeTask {
  const uint8_t* rgba = nullptr;
  uint32_t width = 0;
  uint32_t height = 0;
  ImageFormat format = ImageFormat::Jpeg;
  int quality = 85;
  // bytes (empty on failure), encode milliseconds, error message (empty on success)
  std::function<void(std::vector<uint8_t>, double, std::string)> done;
};

class FrameEncoder {
 public:
  explicit FrameEncoder(unsigned threads);  // 0 = one per core
  ~FrameEncoder();                          // finishes queued tasks, then joins
  FrameEncoder(const FrameEncoder&) = delete;
  FrameEncoder& operator=(const FrameEncoder&) = delete;

  void encode(EncodeTask task);
  unsigned threadCount() const { return static_cast<unsigned>(workers_.size()); }

  // Runs on the calling thread; used by the workers and directly by tests.
  static void run(EncodeTask& task);

 private:
  void workerLoop();

  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<EncodeTask> queue_;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace sss::server
