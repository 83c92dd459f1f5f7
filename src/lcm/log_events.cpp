// The LCM log's events, read with every length checked (log_events.hpp).
// The file is mapped read-only: each check and copy is within its size.
#include "log_events.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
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
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot open LCM log " + path + ": " + std::strerror(errno));
  struct stat st {};
  const bool stat_ok = ::fstat(fd, &st) == 0;
  const int e = errno;
  if (!stat_ok || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw std::runtime_error("cannot read LCM log " + path + ": " + (stat_ok ? "not a regular file" : std::strerror(e)));
  }
  size_ = static_cast<long long>(st.st_size);
  if (size_ > 0) {
    void* m = ::mmap(nullptr, static_cast<size_t>(size_), PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
      const int e = errno;
      ::close(fd);
      throw std::runtime_error("cannot read LCM log " + path + ": " + std::strerror(e));
    }
    ::madvise(m, static_cast<size_t>(size_), MADV_SEQUENTIAL);
    bytes_ = static_cast<const unsigned char*>(m);
  }
  ::close(fd);
}

LogEventReader::~LogEventReader() {
  if (bytes_) ::munmap(const_cast<unsigned char*>(bytes_), static_cast<size_t>(size_));
}

bool LogEventReader::sync_at(long long at) const {
  return at >= 0 && at + 4 <= size_ && big_endian(bytes_ + at, 4) == kSync;
}

long long LogEventReader::find_sync(long long from) const {
  for (long long at = from; at >= 0 && at + 4 <= size_; ++at) {
    const void* p = std::memchr(bytes_ + at, 0xED, static_cast<size_t>(size_ - 3 - at));
    if (!p) return -1;
    at = static_cast<const unsigned char*>(p) - bytes_;
    if (sync_at(at)) return at;
  }
  return -1;
}

const LogEventData* LogEventReader::next() {
  while (pos_ < size_) {
    const long long at = find_sync(pos_);
    if (at < 0) break;
    // the lengths: sane, inside the file, and the event ends where the file
    // or the next event begins; else no event starts here: on to the next sync word
    if (at + kHeader > size_) break;
    const unsigned char* h = bytes_ + at;
    const auto chlen = static_cast<int32_t>(static_cast<uint32_t>(big_endian(h + 20, 4)));
    const auto datalen = static_cast<int32_t>(static_cast<uint32_t>(big_endian(h + 24, 4)));
    const long long end = at + kHeader + static_cast<long long>(chlen) + static_cast<long long>(datalen);
    if (!(chlen > 0 && chlen < kMaxChannel && datalen >= 0 && end <= size_ && (end == size_ || sync_at(end)))) {
      pos_ = at + 1;
      continue;
    }
    if (at > pos_) {
      skipped_ += at - pos_;
      if (first_skip_ < 0) first_skip_ = pos_;
    }
    ev_.eventnum = static_cast<int64_t>(big_endian(h + 4, 8));
    ev_.timestamp = static_cast<int64_t>(big_endian(h + 12, 8));
    ev_.channel.assign(reinterpret_cast<const char*>(h + kHeader), static_cast<size_t>(chlen));
    ev_.data.assign(h + kHeader + chlen, h + kHeader + chlen + datalen);
    ev_.data.push_back('\0');  // (never a zero-size buffer)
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
