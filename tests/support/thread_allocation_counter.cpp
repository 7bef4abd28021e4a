#include "tests/support/thread_allocation_counter.hpp"

#include <sys/prctl.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>

namespace {

constexpr std::size_t kNameCapacity = 16;  // the kernel's TASK_COMM_LEN, with the terminating zero
constexpr int kOther = -1;

struct Watched {
  std::array<char, kNameCapacity> name{};
  std::atomic<long> count{0};
  std::atomic<std::size_t> last_size{0};
};

std::array<Watched, cellguard::testing::ThreadAllocationCounter::kMaxWatched> g_watched;
std::atomic<std::size_t> g_watched_count{0};
std::atomic<long> g_other{0};
std::atomic<bool> g_armed{false};
std::atomic<int> g_generation{0};

// Plain ints: static TLS of the executable, so reading them never allocates.
thread_local int t_generation = -1;
thread_local int t_slot = kOther;

// The calling thread's slot. PR_GET_NAME reads the name without allocating (pthread_getname_np does the same
// for the calling thread); it is asked once per thread and arming.
int slot_of_this_thread() noexcept {
  const int generation = g_generation.load(std::memory_order_acquire);
  if (t_generation != generation) {
    char name[kNameCapacity] = {};
    t_slot = kOther;
    if (::prctl(PR_GET_NAME, name, 0, 0, 0) == 0) {
      const std::size_t n = g_watched_count.load(std::memory_order_acquire);
      for (std::size_t i = 0; i < n; ++i) {
        if (std::strncmp(name, g_watched[i].name.data(), kNameCapacity) == 0) t_slot = static_cast<int>(i);
      }
    }
    t_generation = generation;
  }
  return t_slot;
}

void count(std::size_t size) noexcept {
  if (!g_armed.load(std::memory_order_acquire)) return;
  const int slot = slot_of_this_thread();
  if (slot == kOther) {
    g_other.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  Watched& w = g_watched[static_cast<std::size_t>(slot)];
  w.count.fetch_add(1, std::memory_order_relaxed);
  w.last_size.store(size, std::memory_order_relaxed);
}

int find(std::string_view name) noexcept {
  const std::size_t n = g_watched_count.load(std::memory_order_acquire);
  for (std::size_t i = 0; i < n; ++i) {
    if (name == std::string_view(g_watched[i].name.data())) return static_cast<int>(i);
  }
  return kOther;
}

}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// The sanitizer intercepts malloc; count at operator new only.
namespace {
void* raw_malloc(std::size_t size) { return std::malloc(size); }
}  // namespace
#else
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
namespace {
void* raw_malloc(std::size_t size) { return __libc_malloc(size); }
}  // namespace
extern "C" void* malloc(std::size_t size) {
  count(size);
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  count(n * size);
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t size) {
  count(size);
  return __libc_realloc(p, size);
}
#endif

namespace {
void* allocate(std::size_t size, std::size_t alignment) noexcept {
  count(size);
  if (size == 0) size = 1;
  if (alignment <= alignof(std::max_align_t)) return raw_malloc(size);
  return std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
}
void* allocate_or_throw(std::size_t size, std::size_t alignment) {
  if (void* p = allocate(size, alignment)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return allocate_or_throw(size, 0); }
void* operator new[](std::size_t size) { return allocate_or_throw(size, 0); }
void* operator new(std::size_t size, std::align_val_t a) {
  return allocate_or_throw(size, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t size, std::align_val_t a) {
  return allocate_or_throw(size, static_cast<std::size_t>(a));
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return allocate(size, 0); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return allocate(size, 0); }
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate(size, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  return allocate(size, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace cellguard::testing {

void ThreadAllocationCounter::arm(std::initializer_list<std::string_view> thread_names) {
  g_armed.store(false, std::memory_order_release);
  std::size_t n = 0;
  for (std::string_view name : thread_names) {
    if (n == kMaxWatched) break;
    Watched& w = g_watched[n++];
    w.name.fill('\0');
    name.copy(w.name.data(), kNameCapacity - 1);
    w.count.store(0, std::memory_order_relaxed);
    w.last_size.store(0, std::memory_order_relaxed);
  }
  g_watched_count.store(n, std::memory_order_release);
  g_other.store(0, std::memory_order_relaxed);
  g_generation.fetch_add(1, std::memory_order_acq_rel);
  g_armed.store(true, std::memory_order_release);
}

void ThreadAllocationCounter::disarm() { g_armed.store(false, std::memory_order_release); }

long ThreadAllocationCounter::count(std::string_view thread_name) {
  const int slot = find(thread_name);
  return slot == kOther ? -1 : g_watched[static_cast<std::size_t>(slot)].count.load();
}

std::size_t ThreadAllocationCounter::last_size(std::string_view thread_name) {
  const int slot = find(thread_name);
  return slot == kOther ? 0 : g_watched[static_cast<std::size_t>(slot)].last_size.load();
}

long ThreadAllocationCounter::other() { return g_other.load(); }

std::string ThreadAllocationCounter::summary() {
  std::string s;
  const std::size_t n = g_watched_count.load();
  for (std::size_t i = 0; i < n; ++i) {
    const Watched& w = g_watched[i];
    if (!s.empty()) s += ", ";
    s += w.name.data();
    s += ' ';
    s += std::to_string(w.count.load());
    if (w.count.load() > 0) s += " (last " + std::to_string(w.last_size.load()) + " bytes)";
  }
  s += ", other threads " + std::to_string(g_other.load());
  return s;
}

}  // namespace cellguard::testing
