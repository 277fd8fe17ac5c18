#include "frame_encoder.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <stdexcept>

#include "fault_injection.h"
#include "image_codec.h"

namespace sss::server {

FrameEncoder::FrameEncoder(unsigned threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  workers_.reserve(threads);
  for (unsigned i = 0; i < threads; ++i) workers_.emplace_back([this] { workerLoop(); });
}

FrameEncoder::~FrameEncoder() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void FrameEncoder::encode(EncodeTask task) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(task));
  }
  cv_.notify_one();
}

void FrameEncoder::run(EncodeTask& task) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<uint8_t> bytes;
  std::string error;
  try {
    if (faults::fire(faults::Fault::Encode)) throw std::runtime_error("injected fault");
    bytes = task.format == ImageFormat::Png
                ? encodePng(task.rgba, task.width, task.height)
                : encodeJpeg(task.rgba, task.width, task.height, task.quality);
  } catch (const std::exception& e) {
    error = std::string("encoding failed: ") + e.what();
    bytes.clear();
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  task.done(std::move(bytes), ms, std::move(error));
}

void FrameEncoder::workerLoop() {
  for (;;) {
    EncodeTask task;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping and drained
      task = std::move(queue_.front());
      queue_.pop_front();
    }
    run(task);
  }
}

}  // namespace sss::server
