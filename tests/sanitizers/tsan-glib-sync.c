/* GLib's locks as ThreadSanitizer sees them, for scripts/tsan.sh (LD_PRELOAD into the tests).
 *
 * GLib's GMutex, GRecMutex, GRWLock and GCond are futexes, not pthread's, and GLib is not built
 * with TSan: a thread that takes GST_OBJECT_LOCK (or a pad's stream lock, the bus's, appsink's)
 * after another released it is, for TSan, not ordered after it, and every access the lock
 * protects looks like a race. These wrappers of the GLib calls made through the PLT (by
 * GStreamer, its plugins and ours; GLib's own calls inside itself are direct and stay unseen)
 * call the real function and tell TSan what it did: release before unlock (and before a
 * condition wait lets the mutex go), acquire after lock. The synchronisation itself is GLib's.
 *
 * SPDX-License-Identifier: LGPL-2.1-or-later
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <glib.h>
#include <stdio.h>
#include <stdlib.h>

void __tsan_acquire(void *addr);
void __tsan_release(void *addr);

static void *real(const char *name)
{
  void *f = dlsym(RTLD_NEXT, name);
  if (!f) {
    fprintf(stderr, "tsan-glib-sync: no %s after this library\n", name);
    abort();
  }
  return f;
}

/* REAL(type, name, args): real_NAME, the next definition of NAME (GLib's), looked up once. */
#define REAL(type, name, args)                                                                     \
  static type(*real_##name) args;                                                                  \
  if (!__atomic_load_n(&real_##name, __ATOMIC_ACQUIRE))                                            \
    __atomic_store_n(&real_##name, (type(*) args)real(#name), __ATOMIC_RELEASE);

#define LOCK(name, type)                                                                           \
  void name(type *m)                                                                               \
  {                                                                                                \
    REAL(void, name, (type *));                                                                    \
    real_##name(m);                                                                                \
    __tsan_acquire(m);                                                                             \
  }
#define TRYLOCK(name, type)                                                                        \
  gboolean name(type *m)                                                                           \
  {                                                                                                \
    REAL(gboolean, name, (type *));                                                                \
    const gboolean got = real_##name(m);                                                           \
    if (got)                                                                                       \
      __tsan_acquire(m);                                                                           \
    return got;                                                                                    \
  }
#define UNLOCK(name, type)                                                                         \
  void name(type *m)                                                                               \
  {                                                                                                \
    REAL(void, name, (type *));                                                                    \
    __tsan_release(m);                                                                             \
    real_##name(m);                                                                                \
  }

LOCK(g_mutex_lock, GMutex)
TRYLOCK(g_mutex_trylock, GMutex)
UNLOCK(g_mutex_unlock, GMutex)
LOCK(g_rec_mutex_lock, GRecMutex)
TRYLOCK(g_rec_mutex_trylock, GRecMutex)
UNLOCK(g_rec_mutex_unlock, GRecMutex)
LOCK(g_rw_lock_writer_lock, GRWLock)
TRYLOCK(g_rw_lock_writer_trylock, GRWLock)
UNLOCK(g_rw_lock_writer_unlock, GRWLock)
LOCK(g_rw_lock_reader_lock, GRWLock)
TRYLOCK(g_rw_lock_reader_trylock, GRWLock)
UNLOCK(g_rw_lock_reader_unlock, GRWLock)

void g_cond_wait(GCond *cond, GMutex *mutex)
{
  REAL(void, g_cond_wait, (GCond *, GMutex *));
  __tsan_release(mutex);
  real_g_cond_wait(cond, mutex);
  __tsan_acquire(mutex);
}

gboolean g_cond_wait_until(GCond *cond, GMutex *mutex, gint64 end_time)
{
  REAL(gboolean, g_cond_wait_until, (GCond *, GMutex *, gint64));
  __tsan_release(mutex);
  const gboolean signalled = real_g_cond_wait_until(cond, mutex, end_time);
  __tsan_acquire(mutex);
  return signalled;
}

/* g_once_init_enter's fast path is an atomic load in the caller; the store that publishes the
 * value is GLib's: a release here, so that what was built before it is seen as published. */
gboolean(g_once_init_enter)(volatile void *location)
{
  REAL(gboolean, g_once_init_enter, (volatile void *));
  const gboolean first = real_g_once_init_enter(location);
  if (!first)
    __tsan_acquire((void *)location);
  return first;
}

void(g_once_init_leave)(volatile void *location, gsize result)
{
  REAL(void, g_once_init_leave, (volatile void *, gsize));
  __tsan_release((void *)location);
  real_g_once_init_leave(location, result);
}

/* A GThreadPool hands each item to a worker through GLib's own queue: what the pusher built
 * before g_thread_pool_push (GstTaskPool's task record, which the worker frees) is published
 * to the worker. The pool's function is wrapped to acquire what the push released. */
typedef struct {
  GFunc func;
  gpointer user_data;
} PoolFunc;

static void pool_trampoline(gpointer data, gpointer pool_func)
{
  const PoolFunc *f = (const PoolFunc *)pool_func;
  __tsan_acquire(data);
  f->func(data, f->user_data);
}

GThreadPool *g_thread_pool_new(GFunc func, gpointer user_data, gint max_threads, gboolean exclusive,
                               GError **error)
{
  REAL(GThreadPool *, g_thread_pool_new, (GFunc, gpointer, gint, gboolean, GError **));
  PoolFunc *f = (PoolFunc *)malloc(sizeof *f); /* lives as long as the pool; never freed */
  f->func = func;
  f->user_data = user_data;
  return real_g_thread_pool_new(pool_trampoline, f, max_threads, exclusive, error);
}

gboolean g_thread_pool_push(GThreadPool *pool, gpointer data, GError **error)
{
  REAL(gboolean, g_thread_pool_push, (GThreadPool *, gpointer, GError **));
  __tsan_release(data);
  return real_g_thread_pool_push(pool, data, error);
}
