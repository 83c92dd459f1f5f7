#pragma once
// The LCM log's events, read by nomoto itself (not liblcm's reader, which
// trusted each event's lengths: a data length of 0x7fffffff made it
// allocate 2 GB + 1 and crash). Same wire format as lcm-logger writes: per
// event the sync word 0xEDA1DA01, the event number (int64), the time stamp
// [us] (int64), the channel's length (int32), the data's length (int32),
// the channel, the data; all big-endian.
//
// An event is taken only when its lengths are sane (channel 1..999 bytes,
// data >= 0), it lies inside the file, and it ends where the file or the
// next sync word begins; anything else is damaged bytes, skipped up to the
// next sync word (as liblcm re-synchronises) and counted.
#include <cstdint>
#include <string>
#include <vector>

namespace nomoto {

struct LogEventData {
  int64_t eventnum = 0, timestamp = 0;
  std::string channel;
  std::vector<char> data;
  int32_t datalen = 0;
  long long start = 0, end = 0;  ///< its bytes in the file: [start, end)
};

class LogEventReader {
 public:
  /// Throws std::runtime_error naming the file when it cannot be opened.
  explicit LogEventReader(const std::string& path);
  ~LogEventReader();
  LogEventReader(const LogEventReader&) = delete;
  LogEventReader& operator=(const LogEventReader&) = delete;

  /// The next whole event, or null at the end of the file.
  const LogEventData* next();

  long long file_bytes() const { return size_; }
  /// Where the last whole event ended (the file's size for a whole log).
  long long read_to_byte() const { return last_end_; }
  /// Bytes between whole events that belong to none (damage, skipped).
  long long bytes_skipped() const { return skipped_; }
  /// The first skipped byte (-1: none).
  long long first_skipped_at() const { return first_skip_; }

  /// The header's size: sync word, event number, time, two lengths.
  static constexpr long long kHeader = 28;
  static constexpr uint32_t kSync = 0xEDA1DA01u;
  static constexpr int32_t kMaxChannel = 1000;

 private:
  bool sync_at(long long at) const;
  /// The next sync word at or after `from` (-1: none).
  long long find_sync(long long from) const;

  const unsigned char* bytes_ = nullptr;  ///< the file, mapped read-only (null when empty)
  long long size_ = 0, pos_ = 0, last_end_ = 0, skipped_ = 0, first_skip_ = -1;
  LogEventData ev_;
};

}  // namespace nomoto
