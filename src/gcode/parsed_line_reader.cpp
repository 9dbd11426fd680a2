// read_parsed_lines: read_lines and parse_gcode_line on a second thread, batches of parsed lines
// handed to the caller's thread through a small bounded queue (line_reader.h).

#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "gcode/line_reader.h"

namespace rolypoly::gcode {
namespace {

constexpr std::size_t kLinesPerBatch = 4096;
constexpr std::size_t kBatches = 4;

// Lines back to back in `arena`; every view of `lines` points into it, so it never grows.
struct Batch {
  explicit Batch(std::size_t arena_bytes)
      : arena(new char[arena_bytes]), capacity(arena_bytes), lines(kLinesPerBatch) {}
  std::unique_ptr<char[]> arena;  // not zeroed: every byte is written before it is read
  std::size_t capacity = 0, used = 0;
  std::vector<ParsedLine> lines;
  std::size_t count = 0;
  bool parsed = false;

  bool fits(std::size_t bytes) const { return count < lines.size() && used + bytes <= capacity; }
  void add(std::string_view text, std::size_t number) {
    char* at = arena.get() + used;
    if (!text.empty()) std::memcpy(at, text.data(), text.size());
    used += text.size();
    ParsedLine& line = lines[count++];
    line.text = std::string_view(at, text.size());
    line.number = number;
  }
  void parse() {
    for (std::size_t i = 0; i < count; ++i) parse_gcode_line(lines[i].text, lines[i].parsed);
    parsed = true;
  }
  void clear() { used = 0, count = 0, parsed = false; }
};

// One producer, one consumer: full batches one way, emptied ones back.
class Exchange {
 public:
  explicit Exchange(std::size_t arena_bytes) {
    for (std::size_t i = 0; i < kBatches; ++i)
      free_.push_back(std::make_unique<Batch>(arena_bytes));
  }

  // Producer side. Blocks while every batch is in use; nullptr once the consumer stopped.
  std::unique_ptr<Batch> take_free() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return !free_.empty() || stopped_; });
    if (stopped_) return nullptr;
    std::unique_ptr<Batch> b = std::move(free_.front());
    free_.pop_front();
    return b;
  }
  void give_full(std::unique_ptr<Batch> b) {
    std::lock_guard<std::mutex> lock(mutex_);
    full_.push_back(std::move(b));
    changed_.notify_all();
  }
  // Whether the consumer has nothing to do (it then parses batches itself).
  bool consumer_idle() {
    std::lock_guard<std::mutex> lock(mutex_);
    return full_.empty();
  }
  void finish(Status status) {
    std::lock_guard<std::mutex> lock(mutex_);
    producer_status_.emplace(std::move(status));
    changed_.notify_all();
  }

  // Consumer side. nullptr at the end (producer_status() then says how it ended).
  std::unique_ptr<Batch> take_full() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return !full_.empty() || producer_status_.has_value(); });
    if (full_.empty()) return nullptr;
    std::unique_ptr<Batch> b = std::move(full_.front());
    full_.pop_front();
    return b;
  }
  void give_free(std::unique_ptr<Batch> b) {
    b->clear();
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(b));
    changed_.notify_all();
  }
  void stop() {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
    changed_.notify_all();
  }
  Status producer_status() {
    std::lock_guard<std::mutex> lock(mutex_);
    return producer_status_ ? *producer_status_ : ok_status();
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::unique_ptr<Batch>> free_, full_;
  std::optional<Status> producer_status_;
  bool stopped_ = false;
};

}  // namespace

Status read_parsed_lines(const std::filesystem::path& path, const LineLimits& limits,
                         const ParsedLineFn& on_line, const ProgressFn& progress,
                         std::size_t* truncated_lines) {
  // A line is at most max_line_bytes (longer comments are cut): a batch always holds one.
  const std::size_t arena = limits.max_line_bytes + (std::size_t{256} << 10);
  Exchange exchange(arena);
  std::size_t truncated = 0;
  std::thread producer([&] {
    std::unique_ptr<Batch> batch = exchange.take_free();
    Status s = batch ? ok_status() : Status(make_error(ErrorCode::kCancelled, "stopped"));
    if (batch) {
      s = read_lines(
          path, limits,
          [&](std::string_view text, std::size_t number) -> Status {
            if (!batch->fits(text.size())) {
              // Parsing is the larger half of the work: done here while the other thread has
              // batches to interpret, left to it when it waits, so both stay busy.
              if (!exchange.consumer_idle()) batch->parse();
              exchange.give_full(std::move(batch));
              batch = exchange.take_free();
              if (!batch) return make_error(ErrorCode::kCancelled, "stopped");
            }
            batch->add(text, number);
            return ok_status();
          },
          progress, &truncated);
      if (batch && batch->count > 0) exchange.give_full(std::move(batch));
    }
    exchange.finish(std::move(s));
  });
  std::optional<Error> consumer_error;
  while (std::unique_ptr<Batch> batch = exchange.take_full()) {
    if (!batch->parsed) batch->parse();
    for (std::size_t i = 0; i < batch->count && !consumer_error; ++i) {
      Status s = on_line(batch->lines[i]);
      if (!s.ok()) consumer_error = s.error();
    }
    if (consumer_error) {
      exchange.stop();
      break;
    }
    exchange.give_free(std::move(batch));
  }
  producer.join();
  if (consumer_error) return *consumer_error;
  if (truncated_lines) *truncated_lines = truncated;
  return exchange.producer_status();
}

}  // namespace rolypoly::gcode
