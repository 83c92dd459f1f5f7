#pragma once
// One pool of worker threads for the whole process: the diagnosis's
// candidates, their held-out fits and a fit's files all run on it.
#include <cstddef>
#include <functional>

namespace nomoto {

/// Runs f(0), ..., f(n-1) on the process's one pool (hardware_concurrency()
/// threads in all, the caller among them) and returns when all are done.
/// A parallel_for inside f runs on the same pool: nesting never starts a
/// thread nor puts more threads to work than there are cores, and a caller
/// that waits works on whatever is queued meanwhile. The first exception f
/// throws is rethrown here, after every index has run.
void parallel_for(size_t n, const std::function<void(size_t)>& f);

/// Threads the pool puts to work at once (hardware_concurrency(), at least 1).
size_t parallel_width();

}  // namespace nomoto
