/* A full disk on demand, for the command-line tests: preloaded (LD_PRELOAD), this makes write()
 * fail with ENOSPC on every file whose path contains $TL_ENOSPC_MATCH, after the first
 * $TL_ENOSPC_AFTER bytes of that file (default 0). It stands for a real full disk, which a test
 * cannot make without root; everything else writes as usual. With $TL_SLOW_WRITE_MATCH, writes to
 * matching files first sleep $TL_SLOW_WRITE_MS milliseconds: a render slow enough to be stopped
 * in the middle, whatever the machine's speed. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>

static ssize_t (*real_write)(int, const void*, size_t);

static int matches(int fd, const char* variable) {
    const char* match = getenv(variable);
    if (!match || !*match) return 0;
    char link[64], path[4096];
    snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    ssize_t n = readlink(link, path, sizeof path - 1);
    if (n <= 0) return 0;
    path[n] = '\0';
    return strstr(path, match) != NULL;
}

ssize_t write(int fd, const void* buf, size_t count) {
    if (!real_write) real_write = (ssize_t(*)(int, const void*, size_t))dlsym(RTLD_NEXT, "write");
    if (fd > 2 && matches(fd, "TL_SLOW_WRITE_MATCH")) {
        const char* ms = getenv("TL_SLOW_WRITE_MS");
        usleep((useconds_t)(ms ? atoi(ms) : 100) * 1000u);
    }
    if (fd > 2 && matches(fd, "TL_ENOSPC_MATCH")) {
        const char* after = getenv("TL_ENOSPC_AFTER");
        off_t allowed = after ? (off_t)atoll(after) : 0;
        off_t at = lseek(fd, 0, SEEK_CUR);
        if (at < 0) at = 0;
        if (at >= allowed) {
            errno = ENOSPC;
            return -1;
        }
        if ((off_t)count > allowed - at) count = (size_t)(allowed - at);  /* a short write first */
    }
    return real_write(fd, buf, count);
}
