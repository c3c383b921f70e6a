#include "app/background_writer.h"
#include "core/error.h"

#include "io/atomic_output.h"

#include <filesystem>

namespace morphotex::app {

BackgroundWriter::BackgroundWriter() : thread_([this](std::stop_token stop) { loop(stop); }) {}

BackgroundWriter::~BackgroundWriter() {
  flush();
  thread_.request_stop();
}

void BackgroundWriter::write(const std::string& path, std::string text) {
  {
    std::lock_guard lock(mutex_);
    pending_[path] = std::move(text);
  }
  wake_.notify_one();
}

void BackgroundWriter::remove(const std::string& path) {
  {
    std::lock_guard lock(mutex_);
    pending_[path] = std::nullopt;
  }
  wake_.notify_one();
}

void BackgroundWriter::flush() {
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return pending_.empty() && !working_; });
}

std::string BackgroundWriter::take_error() {
  std::lock_guard lock(mutex_);
  return std::exchange(error_, std::string());
}

int BackgroundWriter::writes() const {
  std::lock_guard lock(mutex_);
  return writes_;
}

void BackgroundWriter::loop(std::stop_token stop) {
  while (true) {
    std::map<std::string, std::optional<std::string>> batch;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, stop, [&] { return !pending_.empty(); });
      if (pending_.empty()) return; // stopped with nothing left to write
      batch.swap(pending_);
      working_ = true;
    }
    std::string error;
    int written = 0;
    for (const auto& [path, text] : batch) {
      try {
        if (text) {
          io::write_file_atomically(path, *text);
          ++written;
        } else {
          std::error_code ec;
          std::filesystem::remove(path, ec);
        }
      } catch (const std::exception& e) {
        error = describe(e);
      }
    }
    {
      std::lock_guard lock(mutex_);
      working_ = false;
      writes_ += written;
      if (!error.empty()) error_ = error;
    }
    done_.notify_all();
  }
}

} // namespace morphotex::app
