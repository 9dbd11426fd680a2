// read_parsed_lines: the file read in blocks on a second thread, its lines split where they
// were read (no copy of each line) and parsed into compact records, handed to the caller's
// thread a block at a time through a small bounded queue (line_reader.h).
//
// A parsed line is about 330 bytes (GcodeLine: 26 values); a block of 256 KB holds about 9,000
// lines. Kept as GcodeLines, a block's parses would be 3 MB written by one core and read back by
// the other; packed (the command, its letters, its values one after another: about 60 bytes for
// a G1 X Y E) they stay in the caches. Lines with a comment, a free text, a line number or a
// checksum, or an error (a few in a hundred) are kept whole.

#include <bit>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "gcode/line_blocks.h"
#include "gcode/line_reader.h"

namespace rolypoly::gcode {
namespace {

constexpr std::size_t kChunkBytes = std::size_t{256} << 10;
constexpr std::size_t kBatches = 4;

// A command without comment, text, line number or checksum, or an empty line: its values are
// Batch::values[values ...] in the order of their letters. Any other line is Batch::whole[values].
struct PackedLine {
  std::uint32_t begin = 0, size = 0;  // text in the block
  std::uint32_t present = 0, numeric = 0;
  std::uint32_t values = 0;
  std::int32_t number = -1, subcode = -1;
  LineKind kind = LineKind::kEmpty;
  char letter = 0;
  bool whole = false;
};

// The command's fields a packed line keeps, one way (parsing) or the other (unpacking).
template <typename From, typename To>
void copy_command_fields(const From& from, To& to) {
  to.kind = from.kind;
  to.letter = from.letter;
  to.number = from.number;
  to.subcode = from.subcode;
  to.present = from.present;
  to.numeric = from.numeric;
}

struct Batch {
  std::unique_ptr<char[]> block;  // not zeroed: every byte is written before it is read
  std::size_t block_bytes = 0;
  std::size_t first_number = 0;  // of its first line; the others follow
  std::vector<PackedLine> lines;
  std::vector<double> values;
  std::vector<GcodeLine> whole;
  bool parsed = false;

  void add(std::string_view text, std::size_t number) {
    if (lines.empty()) first_number = number;
    PackedLine p;
    p.begin = static_cast<std::uint32_t>(text.data() - block.get());
    p.size = static_cast<std::uint32_t>(text.size());
    lines.push_back(p);
  }
  std::string_view text(const PackedLine& p) const { return {block.get() + p.begin, p.size}; }

  void parse() {
    GcodeLine g;
    values.clear();
    whole.clear();
    for (PackedLine& p : lines) {
      parse_gcode_line(text(p), g);
      const bool plain = (g.kind == LineKind::kCommand || g.kind == LineKind::kEmpty) &&
                         g.comment.empty() && g.text.empty() && !g.line_number && !g.checksum;
      if (!plain) {
        p.whole = true;
        p.values = static_cast<std::uint32_t>(whole.size());
        whole.push_back(g);
        continue;
      }
      copy_command_fields(g, p);
      p.values = static_cast<std::uint32_t>(values.size());
      for (std::uint32_t bits = g.numeric; bits != 0; bits &= bits - 1)
        values.push_back(g.values[static_cast<std::size_t>(std::countr_zero(bits))]);
    }
    parsed = true;
  }

  // The line as parsed into `scratch`. `rare_set`: whether scratch's comment, text, name, line
  // number, checksum or error may be set (packed lines have none), updated.
  void unpack(const PackedLine& p, GcodeLine& scratch, bool& rare_set) const {
    if (p.whole) {
      scratch = whole[p.values];
      rare_set = true;
      return;
    }
    if (rare_set) {
      scratch.line_number.reset();
      scratch.checksum.reset();
      scratch.checksum_ok = false;
      scratch.comment = scratch.text = scratch.name = {};
      scratch.error = nullptr;
      scratch.error_column = 0;
      rare_set = false;
    }
    copy_command_fields(p, scratch);
    const double* v = values.data() + p.values;
    for (std::uint32_t bits = p.numeric; bits != 0; bits &= bits - 1)
      scratch.values[static_cast<std::size_t>(std::countr_zero(bits))] = *v++;
  }

  void clear() {
    lines.clear();
    parsed = false;
  }
};

// One producer, one consumer: full batches one way, emptied ones back.
class Exchange {
 public:
  explicit Exchange(std::size_t block_bytes) {
    for (std::size_t i = 0; i < kBatches; ++i) {
      auto b = std::make_unique<Batch>();
      b->block.reset(new char[block_bytes]);
      b->block_bytes = block_bytes;
      free_.push_back(std::move(b));
    }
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

// The reading thread's side: each block the reader fills is a batch; a filled one is parsed
// (while the other thread has batches to interpret; left to it when it waits, so both stay
// busy) and handed over.
class Producer final : public detail::BlockSink {
 public:
  explicit Producer(Exchange& exchange) : exchange_(exchange) {}

  char* next_block(char* current, std::size_t bytes) override {
    if (current != nullptr && batch_) hand_over();
    if (bytes == 0) return nullptr;
    batch_ = exchange_.take_free();
    if (!batch_ || batch_->block_bytes < bytes) return nullptr;
    return batch_->block.get();
  }
  Status add(std::string_view text, std::size_t number) {
    batch_->add(text, number);
    return ok_status();
  }
  // After the reading ended, whatever way: the lines read so far still go to the other thread
  // (an error of theirs comes first).
  void flush() {
    if (batch_) hand_over();
  }

 private:
  void hand_over() {
    if (batch_->lines.empty()) {
      exchange_.give_free(std::move(batch_));
      return;
    }
    if (!exchange_.consumer_idle()) batch_->parse();
    exchange_.give_full(std::move(batch_));
  }

  Exchange& exchange_;
  std::unique_ptr<Batch> batch_;
};

}  // namespace

Status read_parsed_lines(const std::filesystem::path& path, const LineLimits& limits,
                         const ParsedLineFn& on_line, const ProgressFn& progress,
                         std::size_t* truncated_lines) {
  LineLimits blocks = limits;
  blocks.chunk_bytes = kChunkBytes;
  // A block holds the partial line carried over (at most max_line_bytes) and a chunk.
  const std::size_t block_bytes = std::max<std::size_t>(blocks.max_line_bytes, 16) + kChunkBytes;
  Exchange exchange(block_bytes);
  std::size_t truncated = 0;
  std::thread reader([&] {
    Producer producer(exchange);
    Status s = detail::read_lines_in_blocks(
        path, blocks,
        [&](std::string_view text, std::size_t number) { return producer.add(text, number); },
        producer, progress, &truncated);
    producer.flush();
    exchange.finish(std::move(s));
  });
  std::optional<Error> consumer_error;
  ParsedLine line;
  bool rare_set = true;
  while (std::unique_ptr<Batch> batch = exchange.take_full()) {
    const std::size_t count = batch->lines.size();
    for (std::size_t i = 0; i < count && !consumer_error; ++i) {
      const PackedLine& p = batch->lines[i];
      line.text = batch->text(p);
      line.number = batch->first_number + i;
      if (batch->parsed) {
        batch->unpack(p, line.parsed, rare_set);
      } else {
        parse_gcode_line(line.text, line.parsed);
        rare_set = true;
      }
      Status s = on_line(line);
      if (!s.ok()) consumer_error = s.error();
    }
    if (consumer_error) {
      exchange.stop();
      break;
    }
    exchange.give_free(std::move(batch));
  }
  reader.join();
  if (consumer_error) return *consumer_error;
  if (truncated_lines) *truncated_lines = truncated;
  return exchange.producer_status();
}

}  // namespace rolypoly::gcode
