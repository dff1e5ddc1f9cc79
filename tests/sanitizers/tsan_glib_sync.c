/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Linked into the test programs of a -Db_sanitize=thread build only.
 *
 * On Linux GLib's GMutex, GRecMutex, GRWLock and GCond sit directly on
 * futexes, and the system GLib is not instrumented: ThreadSanitizer sees
 * none of their happens-before edges and reports every access they guard as
 * a race. These wrappers interpose the calls that GStreamer, GObject, the
 * plugin and the tests make through the PLT, call GLib's own function and
 * tell TSan about the edge with __tsan_acquire/__tsan_release keyed on the
 * lock. Only the real edge is published: unlock releases, lock acquires.
 *
 * GLib's calls to itself bind directly and are not seen, so the GLib
 * objects that hand data between threads internally (GAsyncQueue, the
 * GOnce initialisers) are wrapped at their entry points the same way: a
 * push releases the queue, a pop that returns an item acquires it.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <glib.h>
#include <sanitizer/tsan_interface.h>

/* The project builds with -fvisibility=hidden; these must interpose. */
#pragma GCC visibility push(default)

/* Defined here as functions: GLib's headers make these macros. */
#undef g_once_init_enter
#undef g_once_init_leave

/* GLib's function of that name, looked up once (races on the lookup write
 * the same value). */
#define REAL(ret, name, params) \
  static ret (*real_##name) params; \
  static ret (*get_##name (void)) params \
  { \
    ret (*f) params = __atomic_load_n (&real_##name, __ATOMIC_RELAXED); \
    if (f == NULL) { \
      f = (ret (*) params) dlsym (RTLD_NEXT, #name); \
      if (f == NULL) \
        g_error ("tsan_glib_sync: no %s in GLib", #name); \
      __atomic_store_n (&real_##name, f, __ATOMIC_RELAXED); \
    } \
    return f; \
  }

REAL (void, g_mutex_lock, (GMutex *))
REAL (void, g_mutex_unlock, (GMutex *))
REAL (gboolean, g_mutex_trylock, (GMutex *))
REAL (void, g_rec_mutex_lock, (GRecMutex *))
REAL (void, g_rec_mutex_unlock, (GRecMutex *))
REAL (gboolean, g_rec_mutex_trylock, (GRecMutex *))
REAL (void, g_rw_lock_writer_lock, (GRWLock *))
REAL (void, g_rw_lock_writer_unlock, (GRWLock *))
REAL (gboolean, g_rw_lock_writer_trylock, (GRWLock *))
REAL (void, g_rw_lock_reader_lock, (GRWLock *))
REAL (void, g_rw_lock_reader_unlock, (GRWLock *))
REAL (gboolean, g_rw_lock_reader_trylock, (GRWLock *))
REAL (void, g_cond_wait, (GCond *, GMutex *))
REAL (gboolean, g_cond_wait_until, (GCond *, GMutex *, gint64))
REAL (void, g_async_queue_push, (GAsyncQueue *, gpointer))
REAL (void, g_async_queue_push_unlocked, (GAsyncQueue *, gpointer))
REAL (void, g_async_queue_push_front, (GAsyncQueue *, gpointer))
REAL (gpointer, g_async_queue_pop, (GAsyncQueue *))
REAL (gpointer, g_async_queue_pop_unlocked, (GAsyncQueue *))
REAL (gpointer, g_async_queue_try_pop, (GAsyncQueue *))
REAL (gpointer, g_async_queue_try_pop_unlocked, (GAsyncQueue *))
REAL (gpointer, g_async_queue_timeout_pop, (GAsyncQueue *, guint64))
REAL (gpointer, g_async_queue_timeout_pop_unlocked, (GAsyncQueue *, guint64))
REAL (gboolean, g_thread_pool_push, (GThreadPool *, gpointer, GError **))
REAL (void, g_slice_free1, (gsize, gpointer))
REAL (gboolean, g_once_init_enter, (volatile void *))
REAL (void, g_once_init_leave, (volatile void *, gsize))

void g_mutex_lock (GMutex * m) { get_g_mutex_lock () (m); __tsan_acquire (m); }
void g_mutex_unlock (GMutex * m) { __tsan_release (m); get_g_mutex_unlock () (m); }
gboolean
g_mutex_trylock (GMutex * m)
{
  gboolean ok = get_g_mutex_trylock () (m);
  if (ok)
    __tsan_acquire (m);
  return ok;
}

void g_rec_mutex_lock (GRecMutex * m) { get_g_rec_mutex_lock () (m); __tsan_acquire (m); }
void g_rec_mutex_unlock (GRecMutex * m) { __tsan_release (m); get_g_rec_mutex_unlock () (m); }
gboolean
g_rec_mutex_trylock (GRecMutex * m)
{
  gboolean ok = get_g_rec_mutex_trylock () (m);
  if (ok)
    __tsan_acquire (m);
  return ok;
}

/* Readers release too: a writer after them must see their reads done. */
void g_rw_lock_writer_lock (GRWLock * l) { get_g_rw_lock_writer_lock () (l); __tsan_acquire (l); }
void g_rw_lock_writer_unlock (GRWLock * l) { __tsan_release (l); get_g_rw_lock_writer_unlock () (l); }
gboolean
g_rw_lock_writer_trylock (GRWLock * l)
{
  gboolean ok = get_g_rw_lock_writer_trylock () (l);
  if (ok)
    __tsan_acquire (l);
  return ok;
}
void g_rw_lock_reader_lock (GRWLock * l) { get_g_rw_lock_reader_lock () (l); __tsan_acquire (l); }
void g_rw_lock_reader_unlock (GRWLock * l) { __tsan_release (l); get_g_rw_lock_reader_unlock () (l); }
gboolean
g_rw_lock_reader_trylock (GRWLock * l)
{
  gboolean ok = get_g_rw_lock_reader_trylock () (l);
  if (ok)
    __tsan_acquire (l);
  return ok;
}

/* The wait gives the mutex up and takes it back. */
void
g_cond_wait (GCond * c, GMutex * m)
{
  __tsan_release (m);
  get_g_cond_wait () (c, m);
  __tsan_acquire (m);
}

gboolean
g_cond_wait_until (GCond * c, GMutex * m, gint64 end_time)
{
  __tsan_release (m);
  gboolean signalled = get_g_cond_wait_until () (c, m, end_time);
  __tsan_acquire (m);
  return signalled;
}

void g_async_queue_push (GAsyncQueue * q, gpointer d) { __tsan_release (q); get_g_async_queue_push () (q, d); }
void g_async_queue_push_unlocked (GAsyncQueue * q, gpointer d) { __tsan_release (q); get_g_async_queue_push_unlocked () (q, d); }
void g_async_queue_push_front (GAsyncQueue * q, gpointer d) { __tsan_release (q); get_g_async_queue_push_front () (q, d); }

#define ACQUIRE_IF(q, item) do { if (item) __tsan_acquire (q); } while (0)
gpointer g_async_queue_pop (GAsyncQueue * q) { gpointer d = get_g_async_queue_pop () (q); ACQUIRE_IF (q, d); return d; }
gpointer g_async_queue_pop_unlocked (GAsyncQueue * q) { gpointer d = get_g_async_queue_pop_unlocked () (q); ACQUIRE_IF (q, d); return d; }
gpointer g_async_queue_try_pop (GAsyncQueue * q) { gpointer d = get_g_async_queue_try_pop () (q); ACQUIRE_IF (q, d); return d; }
gpointer g_async_queue_try_pop_unlocked (GAsyncQueue * q) { gpointer d = get_g_async_queue_try_pop_unlocked () (q); ACQUIRE_IF (q, d); return d; }
gpointer g_async_queue_timeout_pop (GAsyncQueue * q, guint64 t) { gpointer d = get_g_async_queue_timeout_pop () (q, t); ACQUIRE_IF (q, d); return d; }
gpointer g_async_queue_timeout_pop_unlocked (GAsyncQueue * q, guint64 t) { gpointer d = get_g_async_queue_timeout_pop_unlocked () (q, t); ACQUIRE_IF (q, d); return d; }

/* A thread pool hands each item to one of its threads through a queue
 * inside GLib: the push releases the item, and the thread's free of it
 * (GstTaskPool frees its job record with g_slice_free) acquires it. An
 * address nobody released has no sync object, so other frees gain nothing. */
gboolean
g_thread_pool_push (GThreadPool * pool, gpointer data, GError ** error)
{
  __tsan_release (data);
  return get_g_thread_pool_push () (pool, data, error);
}
void
g_slice_free1 (gsize size, gpointer mem)
{
  if (mem)
    __tsan_acquire (mem);
  get_g_slice_free1 () (size, mem);
}

/* One-time initialisation (G_DEFINE_TYPE, g_once_init_*): the slow path
 * that finds it done, and the fast path's atomic load, see the leave. */
gboolean
g_once_init_enter (volatile void *location)
{
  gboolean mine = get_g_once_init_enter () (location);
  if (!mine)
    __tsan_acquire ((void *) location);
  return mine;
}
void
g_once_init_leave (volatile void *location, gsize result)
{
  __tsan_release ((void *) location);
  get_g_once_init_leave () ((void *) location, result);
}

#pragma GCC visibility pop
