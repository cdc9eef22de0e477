#pragma once
// Internal: the allocator behind tensor storage. Large buffers are kept on free lists by size class
// after release and handed out again, so the steady state of a training step (the same sizes every
// step) neither calls malloc/mmap nor takes page faults on fresh pages. Size classes are powers of
// two split in four (at most 25% slack); a request takes a cached buffer of its class or of the
// classes above it up to 1.5 times its size. Small buffers go straight to malloc, which is fast for
// them. The cache holds at most an eighth of physical memory; beyond that buffers are freed.
// Thread-safe. All buffers are 64-byte aligned; buffers of 4 MB and more are 2 MB aligned and
// marked for transparent huge pages (fewer TLB misses in the GEMMs that stream them).
#include <cstddef>

namespace rag6d {

void* allocate_buffer(size_t bytes);         // throws std::bad_alloc
void release_buffer(void* p, size_t bytes);  // bytes as passed to allocate_buffer

// Frees every cached buffer (e.g. before a phase with other sizes); returns the bytes freed.
size_t trim_buffer_cache();

}  // namespace rag6d
