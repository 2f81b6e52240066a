// huge_page_allocator.h — an allocator for the kd-tree waves' large arrays
// (hundreds of MB, written once from the start): blocks of 2 MiB and more are
// 2 MiB-aligned and advised as transparent huge pages, so the kernel maps them in
// 2 MiB faults instead of 4 KiB ones. Measured: the page faults of the first wave
// were a fifth of a default-scene render (docs/benchmarks.md). Contents and
// semantics are those of std::allocator; only the mapping changes.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>

#include <sys/mman.h>

namespace kdar {

template <class T>
struct HugePageAllocator {
    using value_type = T;
    static constexpr std::size_t kHuge = std::size_t(2) << 20;

    HugePageAllocator() = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) {}

    T* allocate(std::size_t n) {
        const std::size_t bytes = n * sizeof(T);
        if (bytes < kHuge) return static_cast<T*>(::operator new(bytes));
        const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
        void* p = std::aligned_alloc(kHuge, rounded);
        if (!p) throw std::bad_alloc();
        madvise(p, rounded, MADV_HUGEPAGE);  // advice only: a refusal changes nothing
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) {
        if (n * sizeof(T) < kHuge) ::operator delete(p);
        else std::free(p);
    }
    template <class U>
    bool operator==(const HugePageAllocator<U>&) const { return true; }
};

}  // namespace kdar
