/* Replays every input in tests/fuzz/regressions/ (crashers and hangs that
 * fuzzing or review found in the case parser, tests/fuzz/fuzz_case.c)
 * through tg_case_load. Each file is loaded in a child process of its own,
 * with a 20 s alarm, so that one crash or hang is reported as that file's
 * failure and the others still run. Passing: the child exits normally and
 * tg_case_load returned TG_OK, or TG_EINPUT with a non-empty message.
 */
#include "check.h"
#include "spawn_util.h"
#include "tangle.h"

/* exit codes of the child, clear of 1 (the sanitizers' exit code) */
enum { CHILD_OK = 10, CHILD_EINPUT = 11, CHILD_OTHER = 12, CHILD_NOMSG = 13 };

static int cmp_name(const void *a, const void *b) { return strcmp((const char *)a, (const char *)b); }

static int load_in_child(const char *path, char *msg, size_t msglen)
{
    int fd[2];
    if (pipe(fd) != 0)
        return -1;
    fflush(stdout);
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        close(fd[0]);
        alarm(20);
        tg_case c;
        tg_error err = {0};
        tg_status st = tg_case_load(path, 0, NULL, &c, &err);
        int code = st == TG_OK ? CHILD_OK
                   : st == TG_EINPUT ? (err.msg[0] ? CHILD_EINPUT : CHILD_NOMSG)
                                     : CHILD_OTHER;
        if (write(fd[1], err.msg, strnlen(err.msg, sizeof err.msg))) {
        }
        close(fd[1]);
        _exit(code);
    }
    close(fd[1]);
    size_t n = 0;
    ssize_t r;
    while (n + 1 < msglen && (r = read(fd[0], msg + n, msglen - 1 - n)) > 0)
        n += (size_t)r;
    msg[n] = '\0';
    close(fd[0]);
    return tg_wait(pid);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0); /* the log survives a crash */
    const char *src = getenv("TG_SOURCE_DIR");
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/tests/fuzz/regressions", src && src[0] ? src : "..");
    DIR *d = opendir(dir);
    CHECK("the regressions folder tests/fuzz/regressions exists", d != NULL);
    if (!d)
        return check_done();
    /* sorted, so the log reads the same every time */
    char names[512][256];
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) && n < 512) {
        if (e->d_name[0] == '.')
            continue;
        snprintf(names[n++], sizeof names[0], "%s", e->d_name);
    }
    closedir(d);
    qsort(names, (size_t)n, sizeof names[0], cmp_name);
    int tried = 0;
    for (int k = 0; k < n; k++) {
        char path[4400], msg[1100], what[700];
        snprintf(path, sizeof path, "%s/%s", dir, names[k]);
        struct stat st;
        if (stat(path, &st) != 0 || !S_ISREG(st.st_mode) || !strcmp(names[k], "README.md"))
            continue;
        tried++;
        int ws = load_in_child(path, msg, sizeof msg);
        const char *how;
        int ok = 0;
        if (ws < 0) how = "could not be run";
        else if (WIFSIGNALED(ws)) how = WTERMSIG(ws) == SIGALRM ? "hung (20 s alarm)" : "crashed (signal)";
        else if (WEXITSTATUS(ws) == CHILD_OK) { how = "accepted"; ok = 1; }
        else if (WEXITSTATUS(ws) == CHILD_EINPUT) { how = "refused with a message"; ok = 1; }
        else if (WEXITSTATUS(ws) == CHILD_NOMSG) how = "refused without a message";
        else if (WEXITSTATUS(ws) == CHILD_OTHER) how = "returned a status other than TG_OK or TG_EINPUT";
        else how = "exited by itself (a sanitizer report above?)";
        if (WIFSIGNALED(ws))
            snprintf(what, sizeof what, "%s: %s, signal %d", names[k], how, WTERMSIG(ws));
        else if (!ok && WEXITSTATUS(ws) != CHILD_OTHER && WEXITSTATUS(ws) != CHILD_NOMSG)
            snprintf(what, sizeof what, "%s: %s, status %d", names[k], how, WEXITSTATUS(ws));
        else
            snprintf(what, sizeof what, "%s: %s%s%.400s", names[k], how, msg[0] ? ": " : "", msg);
        CHECK(what, ok);
    }
    CHECK("at least one regression input", tried > 0);
    return check_done();
}
