#pragma once

#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>

namespace morphotex::app {

/// Writes files on its own thread, each atomically (a temporary name, then a
/// rename), so that the UI thread never waits for a disk: the viewer's
/// autosave after every edit. Only the latest text per path is kept, so edits
/// that come faster than the disk coalesce into one write; a removal is
/// ordered with the writes to the same path (a save removes the autosave and
/// no earlier write brings it back).
class BackgroundWriter {
public:
  BackgroundWriter();
  ~BackgroundWriter(); ///< writes what is pending, then joins
  BackgroundWriter(const BackgroundWriter&) = delete;
  BackgroundWriter& operator=(const BackgroundWriter&) = delete;

  void write(const std::string& path, std::string text);
  void remove(const std::string& path);
  /// Waits until everything asked for so far is done.
  void flush();
  /// The last failure ("PATH: No space left on device"), once; empty if none.
  [[nodiscard]] std::string take_error();
  /// Writes done so far (coalesced ones count once).
  [[nodiscard]] int writes() const;

private:
  void loop(std::stop_token stop);

  mutable std::mutex mutex_;
  std::condition_variable_any wake_, done_;
  std::map<std::string, std::optional<std::string>> pending_; ///< path -> text, or nothing: remove it
  bool working_ = false;
  int writes_ = 0;
  std::string error_;
  std::jthread thread_; // last: starts after everything above exists
};

} // namespace morphotex::app
