/*
 * main.c - w3d-server: flags, the map, the SSH host key, the log, then the
 * event loop.
 */
#include <stdio.h>
#include <time.h>
#include <unistd.h>

#include "config.h"
#include "log.h"
#include "server.h"
#include "ssh.h"
#include "w3d/map.h"

enum { EXIT_USAGE = 2 };

int main(int argc, char **argv)
{
    struct config cfg;
    config_default(&cfg);
    int r = config_parse(&cfg, argc, argv);
    if (r != 0)
        return r > 0 ? 0 : EXIT_USAGE;

    struct map m;
    char err[MAP_ERR_MAX];
    if ((cfg.map_path ? map_load(&m, cfg.map_path, err, sizeof err)
                      : map_load_default(&m, err, sizeof err)) < 0) {
        fprintf(stderr, "w3d-server: %s\n", err);
        return EXIT_USAGE;
    }
    /* After the map, so that a bad map never leaves a new key behind. */
    struct sshd_host *ssh = NULL;
    if (cfg.ssh_port != 0 &&
        !(ssh = sshd_host_open(cfg.host_key, err, sizeof err))) {
        fprintf(stderr, "w3d-server: %s\n", err);
        map_free(&m);
        return EXIT_USAGE;
    }
    if (!cfg.seed_set)
        cfg.seed = (uint64_t)time(NULL) ^ ((uint64_t)getpid() << 32);

    struct log log;
    if (log_open(&log, cfg.log_level, STDERR_FILENO) < 0)
        log_msg(&log, LOG_WARN, "log: no writer thread, so a log that is "
                                "not read can stall the server");
    r = server_run(&cfg, &m, &log, ssh);
    sshd_host_free(ssh);
    map_free(&m);
    log_close(&log);
    return r;
}
