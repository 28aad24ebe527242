/* The run's key file (cov/key.h). */
#define _GNU_SOURCE
#include "cov/key.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

int cov_key_load(const char *path, uint8_t key[COV_AUTH_KEY_SIZE], cov_error *e)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) {
        cov_error_set(e, "key file '%s': cannot open: %s", path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        cov_error_set(e, "key file '%s': not a regular file", path);
        close(fd);
        return -1;
    }
    if (st.st_mode & (S_IRWXG | S_IRWXO)) {
        cov_error_set(e, "key file '%s': its group or others may read or write it (mode %04o): "
                      "the key must be the owner's alone (chmod 600 '%s')", path,
                      (unsigned)(st.st_mode & 07777), path);
        close(fd);
        return -1;
    }
    if (st.st_size != COV_AUTH_KEY_SIZE) {
        cov_error_set(e, "key file '%s': %lld bytes, a key is exactly %d (make one with "
                      "'head -c %d /dev/urandom > FILE')", path, (long long)st.st_size,
                      COV_AUTH_KEY_SIZE, COV_AUTH_KEY_SIZE);
        close(fd);
        return -1;
    }
    ssize_t n = read(fd, key, COV_AUTH_KEY_SIZE);
    close(fd);
    if (n != COV_AUTH_KEY_SIZE) {
        cov_error_set(e, "key file '%s': cannot read its %d bytes", path, COV_AUTH_KEY_SIZE);
        return -1;
    }
    return 0;
}

/* This process's PID namespace (its inode number; 0 if unknown): a PID is
 * looked up only among the covruns of the same namespace. */
static unsigned long pid_ns(void)
{
    struct stat st;
    return stat("/proc/self/ns/pid", &st) == 0 ? (unsigned long)st.st_ino : 0ul;
}

/* The key folders of covruns that are gone (killed with SIGKILL: nothing
 * removed theirs), named covrun-key-NS-PID-XXXXXX by cov_key_make: this
 * user's, of this PID namespace, whose PID no longer runs. */
static void sweep(const char *tmp)
{
    const unsigned long ns = pid_ns();
    if (!ns)
        return;
    DIR *d = opendir(tmp);
    if (!d)
        return;
    struct dirent *de;
    while ((de = readdir(d))) {
        long pid;
        unsigned long their_ns;
        char tail[16];
        if (sscanf(de->d_name, "covrun-key-%lu-%ld-%15s", &their_ns, &pid, tail) != 3 ||
            their_ns != ns || pid <= 0 || kill((pid_t)pid, 0) == 0 || errno != ESRCH)
            continue;
        char dir[COV_PATH_MAX], file[COV_PATH_MAX + 8];
        struct stat st;
        snprintf(dir, sizeof dir, "%s/%s", tmp, de->d_name);
        if (lstat(dir, &st) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != geteuid())
            continue;
        snprintf(file, sizeof file, "%s/key", dir);
        unlink(file);
        rmdir(dir);
    }
    closedir(d);
}

int cov_key_make(char *path, size_t size, cov_error *e)
{
    uint8_t key[COV_AUTH_KEY_SIZE];
    size_t got = 0;
    while (got < sizeof key) {
        ssize_t n = getrandom(key + got, sizeof key - got, 0);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            cov_error_fail(e, "cannot draw the run's key (getrandom): %s", strerror(errno));
            return -1;
        }
        got += (size_t)n;
    }
    const char *tmp = getenv("TMPDIR");
    if (!tmp || !*tmp)
        tmp = "/tmp";
    sweep(tmp);
    char dir[COV_PATH_MAX];
    int w = snprintf(dir, sizeof dir, "%s/covrun-key-%lu-%ld-XXXXXX", tmp, pid_ns(),
                     (long)getpid());
    if (w < 0 || (size_t)w >= sizeof dir || !mkdtemp(dir)) { /* mkdtemp: mode 0700 */
        cov_error_fail(e, "cannot make a private folder for the run's key in %s: %s", tmp,
                       w < 0 || (size_t)w >= sizeof dir ? "path too long" : strerror(errno));
        return -1;
    }
    w = snprintf(path, size, "%s/key", dir);
    int fd = w < 0 || (size_t)w >= size
                 ? -1
                 : open(path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
    int ok = fd >= 0 && fchmod(fd, 0600) == 0 && write(fd, key, sizeof key) == (ssize_t)sizeof key;
    int err = errno;
    if (fd >= 0 && close(fd) != 0)
        ok = 0;
    memset(key, 0, sizeof key);
    if (!ok) {
        cov_error_fail(e, "cannot write the run's key file in %s: %s", dir, strerror(err));
        if (fd >= 0)
            unlink(path);
        rmdir(dir);
        return -1;
    }
    return 0;
}

void cov_key_remove(const char *path)
{
    if (!path || !*path)
        return;
    unlink(path);
    char dir[COV_PATH_MAX];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash) {
        *slash = '\0';
        rmdir(dir);
    }
}
