/*
 * config.h - w3d-server's settings: every limit and default in one place,
 * with its unit, and the command line that sets them.
 */
#ifndef W3D_CONFIG_H
#define W3D_CONFIG_H

#include <stdbool.h>
#include <stdint.h>

#include "w3d/look.h"
#include "w3d/version.h"

enum { SERVER_THREADS_MAX = 256 }; /* --threads at most */

enum log_level { LOG_ERROR, LOG_WARN, LOG_INFO, LOG_DEBUG, LOG_LEVELS };

/* Their names, as --log-level takes them and log lines show them (log.c). */
extern const char *const log_level_names[LOG_LEVELS];

struct config {
    const char *bind;          /* address to listen on; NULL = all (IPv6 and
                                * IPv4) */
    int port;                  /* TCP port; 0 picks a free one */
    int ssh_port;              /* TCP port for SSH players; 0 = no SSH */
    const char *host_key;      /* the SSH host key's file, made (Ed25519,
                                * mode 0600) if missing */
    const char *map_path;      /* NULL = the built-in map */
    int tick_hz;               /* simulation ticks (and most frames) per second */
    int max_clients;           /* players at once; more get a polite line */
    int max_per_ip;            /* connections at once from one address (an
                                * IPv6 address counts by its /64); 0 = no
                                * limit */
    int connect_rate;          /* new connections per second from one
                                * address, with bursts of 4x; 0 = no limit */
    double idle_timeout;       /* seconds without a key before a player is
                                * removed; 0 = never */
    double negotiation_timeout;/* seconds a client may take to show it is a
                                * terminal: a key, a window size (NAWS) or a
                                * terminal type; 0 = never */
    double stall_timeout;      /* seconds output may stay stuck before the
                                * client is dropped */
    int input_rate;            /* input bytes per second per client: beyond
                                * it reads pause (the rest waits in the
                                * kernel, TCP slows the sender) */
    double input_flood_timeout;/* seconds a client may stay over input_rate
                                * (bytes still waiting while reads are
                                * paused) before it is closed; 0 = never */
    int output_cap;            /* bytes of output queued per client at most
                                * beyond one frame */
    double fov_deg;            /* players' field of view */
    int bots;                  /* computer players kept in the world */
    double round_time;         /* seconds a round lasts; 0 = no end */
    enum look look_max;        /* the best look any client gets; each gets
                                * the best its terminal shows up to it */
    uint64_t seed;             /* world seed (spawn tie-breaks, headings) */
    bool seed_set;             /* --seed given; else the server picks one */
    enum log_level log_level;
    int threads;               /* threads that render, encode and send the
                                * tick's frames (the main one among them),
                                * 1..SERVER_THREADS_MAX; default the online
                                * CPUs */
    bool proxy_protocol;       /* every connection to port (telnet; not
                                * ssh_port) starts with a PROXY
                                * protocol header (v1 or v2, from a load
                                * balancer such as HAProxy): its source
                                * address is the peer for the logs and the
                                * per-address limits; off by default */
};

/* Defaults (see config.c for the values and why). */
void config_default(struct config *c);

/*
 * Parse the command line into *c (which holds the defaults).  Returns 0 to
 * run, 1 when -h, --help or --version was printed (exit 0), or -1 after
 * printing a message for a bad flag to stderr (exit 2).
 */
int config_parse(struct config *c, int argc, char **argv);

#endif
