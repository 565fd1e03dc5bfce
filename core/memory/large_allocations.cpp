// Large blocks on transparent huge pages. The first touch of fresh memory is a page fault per
// 4 KiB page, and where faults are dear (virtual machines: 2.2 ms per MiB measured on the
// 2-core CI machine, 60 times the cost of writing the memory again) a 2M-face upload spent most
// of its read, repair and write in them. Linux leaves huge pages to madvise by default
// (/sys/kernel/mm/transparent_hugepage/enabled = madvise), so blocks of a few MiB and up are
// advised as they are handed out: one fault per 2 MiB. The 2M-face GLB then reads in 0.26 s
// instead of 1.1 s. glibc's own switch for this (GLIBC_TUNABLES=glibc.malloc.hugetlb=1) is read
// from the environment at start-up only, which a library cannot set.
//
// Large blocks also come from the heap rather than from mappings of their own (see HeapBlocks).
//
// This replaces the global operator new (the program's definition wins over libstdc++'s, and
// every executable that links remesh_core pulls this member in to resolve it); operator delete
// stays libstdc++'s, which frees what malloc gave. Sanitizer builds keep their own allocator,
// which checks that new and delete pair up.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define NONOBTUSE_OWN_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define NONOBTUSE_OWN_ALLOCATOR 1
#endif
#endif

#if !defined(NONOBTUSE_OWN_ALLOCATOR) && defined(__linux__)
#include <malloc.h>
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
// Below two huge pages a block may not hold one whole aligned page.
constexpr std::size_t kAdviseFrom = 2 * kHugePage;

// The whole huge pages inside [p, p + n). Advice is a hint: an error (no THP support) changes
// nothing but the speed.
void advise_huge_pages(void* p, std::size_t n) {
  const auto begin = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t lo = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t hi = (begin + n) & ~(kHugePage - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
}

// glibc maps every block over 32 MiB (its largest mmap threshold) on its own and unmaps it when
// freed, so each big temporary (a tree of a 2M-face input holds 300 MB) came back as fresh pages
// the kernel zeroes again: 12 % of a 2.2M-face job was clear_page. From the heap, a freed block
// is reused. The top of the heap is returned to the system past kKeepFree, so a service keeps
// that much at most after a big job.
constexpr int kKeepFree = 512 << 20;

struct HeapBlocks {
  HeapBlocks() {
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, kKeepFree);
  }
} heap_blocks;

}  // namespace

void* operator new(std::size_t n) {
  for (;;) {
    if (void* p = std::malloc(n ? n : 1)) {
      if (n >= kAdviseFrom) advise_huge_pages(p, n);
      return p;
    }
    const std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

void* operator new[](std::size_t n) {
  return ::operator new(n);
}
#endif
