/*
 * server.h - w3d-server's event loop: sockets, clients, the tick.
 */
#ifndef W3D_SERVER_H
#define W3D_SERVER_H

#include "config.h"
#include "log.h"
#include "ssh.h"
#include "w3d/map.h"

/*
 * Listen as cfg says and serve players on map m until SIGINT or SIGTERM:
 * telnet on cfg->port and, with host key ssh (NULL: no SSH), SSH on
 * cfg->ssh_port.  The map and the host are borrowed for the whole run.
 * Returns the process exit status: 0 after a graceful shutdown, 1 if the
 * server could not start (the reason is logged).
 */
int server_run(const struct config *cfg, const struct map *m,
               const struct log *log, struct sshd_host *ssh);

#endif
