#pragma once
// Per-session memory for Asio/Beast completion handlers, so that a frame write does not call
// malloc. Asio's own per-thread cache keeps only two blocks, and with one write in flight per
// subscriber (200 at once) nearly every operation missed it: ~9 mallocs per delivered frame.
// Each session owns a few fixed slots; an operation larger than a slot, or one that finds every
// slot busy, falls back to operator new, so correctness never depends on the slot size.
// Used from the event loop's thread only.

#include <array>
#include <cstddef>
#include <memory>
#include <new>
#include <utility>

namespace windlog::daemon::server {

class HandlerMemory {
 public:
  static constexpr std::size_t kSlotBytes = 1024;
  static constexpr std::size_t kSlots = 4;  // a read, a write, and what they post

  HandlerMemory() = default;
  HandlerMemory(const HandlerMemory&) = delete;
  HandlerMemory& operator=(const HandlerMemory&) = delete;

  void* allocate(std::size_t bytes) {
    if (bytes <= kSlotBytes) {
      for (Slot& s : slots_) {
        if (!s.used) {
          s.used = true;
          return s.bytes;
        }
      }
    }
    ++fallbacks_;
    return ::operator new(bytes);
  }

  void deallocate(void* p) {
    for (Slot& s : slots_) {
      if (p == s.bytes) {
        s.used = false;
        return;
      }
    }
    ::operator delete(p);
  }

  // Allocations that went to operator new (for tests and diagnostics).
  std::size_t fallbacks() const { return fallbacks_; }

 private:
  struct Slot {
    alignas(std::max_align_t) std::byte bytes[kSlotBytes];
    bool used = false;
  };
  std::array<Slot, kSlots> slots_{};
  std::size_t fallbacks_ = 0;
};

// The associated allocator of a session's handlers. It shares ownership of the memory, because
// Asio destroys an abandoned operation (and with it, possibly, the last reference to the
// session) before it returns the operation's memory.
template <class T>
class HandlerAllocator {
 public:
  using value_type = T;

  explicit HandlerAllocator(std::shared_ptr<HandlerMemory> memory) : memory_(std::move(memory)) {}
  template <class U>
  HandlerAllocator(const HandlerAllocator<U>& other) noexcept : memory_(other.memory_) {}

  T* allocate(std::size_t n) {
    if constexpr (alignof(T) > alignof(std::max_align_t)) {
      return static_cast<T*>(::operator new(sizeof(T) * n, std::align_val_t(alignof(T))));
    } else {
      return static_cast<T*>(memory_->allocate(sizeof(T) * n));
    }
  }
  void deallocate(T* p, std::size_t) {
    if constexpr (alignof(T) > alignof(std::max_align_t)) {
      ::operator delete(p, std::align_val_t(alignof(T)));
    } else {
      memory_->deallocate(p);
    }
  }

  template <class U>
  bool operator==(const HandlerAllocator<U>& other) const noexcept {
    return memory_ == other.memory_;
  }

 private:
  template <class>
  friend class HandlerAllocator;
  std::shared_ptr<HandlerMemory> memory_;
};

// A completion handler with the session's allocator attached (Asio finds it through
// allocator_type / get_allocator()).
template <class F>
struct WithHandlerMemory {
  F f;
  std::shared_ptr<HandlerMemory> memory;
  using allocator_type = HandlerAllocator<char>;
  allocator_type get_allocator() const noexcept { return allocator_type(memory); }
  template <class... Args>
  void operator()(Args&&... args) {
    f(std::forward<Args>(args)...);
  }
};

template <class F>
WithHandlerMemory<F> with_memory(const std::shared_ptr<HandlerMemory>& memory, F f) {
  return {std::move(f), memory};
}

}  // namespace windlog::daemon::server
