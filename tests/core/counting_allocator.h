/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * A counting malloc for the allocation tests: a program that includes this
 * (once) replaces malloc and its kin, so operator new and the allocations
 * inside OpenCV, GLib and libstdc++ count too. Only allocations on a thread
 * inside a Counting's lifetime count. With AE_ALLOCATION_TRACE set, each
 * counted allocation prints its stack.
 */
#pragma once

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>

#include <execinfo.h>
#include <unistd.h>

extern "C" {
void *__libc_malloc(std::size_t size);
void *__libc_calloc(std::size_t n, std::size_t size);
void *__libc_realloc(void *p, std::size_t size);
void *__libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void *p);
}

namespace {

std::atomic<long> g_allocations{0};
thread_local bool t_counting = false;
thread_local bool t_in_trace = false;
bool g_trace = false;

void counted()
{
	if (!t_counting || t_in_trace)
		return;
	g_allocations.fetch_add(1, std::memory_order_relaxed);
	if (g_trace) {
		t_in_trace = true;
		void *frames[32];
		const int n = backtrace(frames, 32);
		static const char kHead[] = "--- allocation in a counted frame:\n";
		if (write(2, kHead, sizeof(kHead) - 1) < 0) {
		}
		backtrace_symbols_fd(frames, n, 2);
		t_in_trace = false;
	}
}

/* Reads AE_ALLOCATION_TRACE; call first in main(). */
void counting_allocator_init()
{
	g_trace = std::getenv("AE_ALLOCATION_TRACE") != nullptr;
	if (g_trace) {
		/* backtrace() loads libgcc on its first call: not inside a count. */
		void *frame[1];
		backtrace(frame, 1);
	}
}

/* Counts the allocations of this thread while it lives. */
class Counting
{
public:
	Counting() : start_(g_allocations.load()) { t_counting = true; }
	~Counting() { t_counting = false; }
	long count() const { return g_allocations.load() - start_; }

private:
	long start_;
};

} /* namespace */

extern "C" {

void *malloc(std::size_t size)
{
	counted();
	return __libc_malloc(size);
}

void *calloc(std::size_t n, std::size_t size)
{
	counted();
	return __libc_calloc(n, size);
}

void *realloc(void *p, std::size_t size)
{
	counted();
	return __libc_realloc(p, size);
}

void free(void *p)
{
	__libc_free(p);
}

void *memalign(std::size_t alignment, std::size_t size);
void *memalign(std::size_t alignment, std::size_t size)
{
	counted();
	return __libc_memalign(alignment, size);
}

void *aligned_alloc(std::size_t alignment, std::size_t size)
{
	counted();
	return __libc_memalign(alignment, size);
}

int posix_memalign(void **out, std::size_t alignment, std::size_t size)
{
	if (alignment % sizeof(void *) != 0 || (alignment & (alignment - 1)) != 0)
		return EINVAL;
	counted();
	void *p = __libc_memalign(alignment, size);
	if (!p)
		return ENOMEM;
	*out = p;
	return 0;
}

} /* extern "C" */
