/* sp_shim.c - a test-only LD_PRELOAD library that lets the real libserialport 0.1.1 open a
 * pseudo-terminal as if it were a UART. The library looks the port up in sysfs (__lxstat and
 * readlink on /sys/class/tty/pts/N, which does not exist for ptys) and reads the modem lines
 * with ioctl(TIOCMGET) (which a pty rejects with ENOTTY). This answers exactly those calls and
 * passes every other call through, so the real sp_open, sp_set_*, sp_blocking_read/write and
 * sp_drain paths run. Never linked into anything but tests. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdarg.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#define PTS_SYSFS "/sys/class/tty/pts/"

static int is_pts_sysfs(const char *path)
{
    return path && strncmp(path, PTS_SYSFS, sizeof PTS_SYSFS - 1) == 0;
}

int __lxstat(int ver, const char *path, struct stat *st);
int __lxstat(int ver, const char *path, struct stat *st)
{
    if (is_pts_sysfs(path)) {
        memset(st, 0, sizeof *st);
        st->st_mode = S_IFLNK | 0777; /* a sysfs class entry is a symlink to the device */
        return 0;
    }
    int (*real)(int, const char *, struct stat *) = (int (*)(int, const char *, struct stat *))dlsym(RTLD_NEXT, "__lxstat");
    return real ? real(ver, path, st) : lstat(path, st);
}

ssize_t readlink(const char *path, char *buf, size_t n)
{
    if (is_pts_sysfs(path)) {
        static const char target[] = "../../devices/virtual/tty/pts"; /* a virtual (native) tty */
        const size_t k = sizeof target - 1 < n ? sizeof target - 1 : n;
        memcpy(buf, target, k);
        return (ssize_t)k;
    }
    ssize_t (*real)(const char *, char *, size_t) = (ssize_t (*)(const char *, char *, size_t))dlsym(RTLD_NEXT, "readlink");
    return real(path, buf, n);
}

int ioctl(int fd, unsigned long req, ...)
{
    va_list ap;
    va_start(ap, req);
    void *arg = va_arg(ap, void *);
    va_end(ap);
    int (*real)(int, unsigned long, ...) = (int (*)(int, unsigned long, ...))dlsym(RTLD_NEXT, "ioctl");
    const int r = real(fd, req, arg);
    if (r < 0 && errno == ENOTTY && (req == TIOCMGET || req == TIOCMSET || req == TIOCMBIS || req == TIOCMBIC)) {
        if (req == TIOCMGET && arg)
            *(int *)arg = TIOCM_DTR | TIOCM_RTS | TIOCM_CTS | TIOCM_DSR | TIOCM_CAR;
        errno = 0;
        return 0;
    }
    return r;
}
