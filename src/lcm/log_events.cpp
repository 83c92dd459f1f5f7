// The LCM log's events, read with every length checked (log_events.hpp).
#include "log_events.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace nomoto {
namespace {
uint64_t big_endian(const unsigned char* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}
}  // namespace

LogEventReader::LogEventReader(const std::string& path) {
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_) throw std::runtime_error("cannot open LCM log " + path + ": " + std::strerror(errno));
  std::error_code ec;
  const auto n = std::filesystem::file_size(path, ec);
  if (ec) {
    std::fclose(f_);
    f_ = nullptr;
    throw std::runtime_error("cannot read LCM log " + path + ": " + ec.message());
  }
  size_ = static_cast<long long>(n);
}

LogEventReader::~LogEventReader() {
  if (f_) std::fclose(f_);
}

bool LogEventReader::read_at(long long at, void* out, size_t n) {
  if (at < 0 || at + static_cast<long long>(n) > size_) return false;
  if (std::fseek(f_, static_cast<long>(at), SEEK_SET) != 0) return false;
  return std::fread(out, 1, n, f_) == n;
}

bool LogEventReader::sync_at(long long at) {
  unsigned char b[4];
  return read_at(at, b, 4) && big_endian(b, 4) == kSync;
}

long long LogEventReader::find_sync(long long from) {
  if (from < 0 || from + 4 > size_) return -1;
  if (std::fseek(f_, static_cast<long>(from), SEEK_SET) != 0) return -1;
  uint32_t word = 0;
  long long at = from;
  int have = 0;
  for (int c; (c = std::fgetc(f_)) != EOF; ++at) {
    word = (word << 8) | static_cast<uint32_t>(c);
    if (++have >= 4 && word == kSync) return at - 3;
  }
  return -1;
}

const LogEventData* LogEventReader::next() {
  while (pos_ < size_) {
    const long long at = find_sync(pos_);
    if (at < 0) break;
    unsigned char h[kHeader];
    bool whole = read_at(at, h, sizeof h);
    const int64_t num = static_cast<int64_t>(big_endian(h + 4, 8));
    const int64_t stamp = static_cast<int64_t>(big_endian(h + 12, 8));
    const auto chlen = static_cast<int32_t>(static_cast<uint32_t>(big_endian(h + 20, 4)));
    const auto datalen = static_cast<int32_t>(static_cast<uint32_t>(big_endian(h + 24, 4)));
    // the lengths: sane, inside the file, and the event ends where the file
    // or the next event begins
    const long long end = at + kHeader + static_cast<long long>(chlen) + static_cast<long long>(datalen);
    whole = whole && chlen > 0 && chlen < kMaxChannel && datalen >= 0 && end <= size_ && (end == size_ || sync_at(end));
    if (whole) {
      ev_.channel.assign(static_cast<size_t>(chlen), '\0');
      ev_.data.assign(static_cast<size_t>(datalen) + 1, '\0');  // (+1: never a zero-size buffer)
      whole = read_at(at + kHeader, ev_.channel.data(), ev_.channel.size()) &&
              read_at(at + kHeader + chlen, ev_.data.data(), static_cast<size_t>(datalen));
    }
    if (!whole) {  // no event starts here: on to the next sync word
      pos_ = at + 1;
      continue;
    }
    if (at > pos_) {
      skipped_ += at - pos_;
      if (first_skip_ < 0) first_skip_ = pos_;
    }
    ev_.eventnum = num;
    ev_.timestamp = stamp;
    ev_.datalen = datalen;
    ev_.start = at;
    ev_.end = end;
    pos_ = last_end_ = end;
    return &ev_;
  }
  // the bytes past the last whole event are a cut (read_to_byte < file_bytes)
  return nullptr;
}

}  // namespace nomoto
