/*
 * config.c - defaults and command-line flags of w3d-server.
 *
 * The defaults are sized for a server run for friends or a classroom on a
 * small machine: a thousand players at 30 ticks per second fit on one core
 * (docs/benchmarks.md), and every limit that protects the other players from
 * a broken or hostile client is on by default (docs/operations.md).
 */
#include "config.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "w3d/world.h"

enum {
    DEFAULT_PORT = 2323,
    DEFAULT_SSH_PORT = 2222,
    DEFAULT_TICK_HZ = 30,
    /* Below 10 ticks a second, one tick of walking at the world's speeds
     * would be longer than its collision rules allow (world_init refuses
     * it; docs/world.md "Configuration"). */
    TICK_HZ_MIN = 10,
    TICK_HZ_MAX = 1000,
    DEFAULT_MAX_CLIENTS = 1000,
    DEFAULT_MAX_PER_IP = 32,
    DEFAULT_CONNECT_RATE = 10,      /* per second and address, bursts of 40 */
    DEFAULT_INPUT_RATE = 4096,      /* bytes/s: a held key is ~100 */
    DEFAULT_OUTPUT_CAP = 64 * 1024, /* bytes beyond one frame */
    OUTPUT_CAP_MIN = 1024
};

static const double default_idle_timeout = 600.0;        /* seconds */
static const double default_negotiation_timeout = 60.0;  /* seconds */
static const double default_stall_timeout = 10.0;        /* seconds */
static const double default_input_flood_timeout = 5.0;   /* seconds */
static const double default_fov = 60.0;                  /* degrees */
/* In the working directory, like a map given without a path. */
static const char default_host_key[] = "w3d_host_ed25519";

/* One frame thread per online CPU, within 1..SERVER_THREADS_MAX. */
static int default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > SERVER_THREADS_MAX ? SERVER_THREADS_MAX : (int)n;
}

void config_default(struct config *c)
{
    *c = (struct config){
        .bind = NULL,
        .port = DEFAULT_PORT,
        .ssh_port = DEFAULT_SSH_PORT,
        .host_key = default_host_key,
        .map_path = NULL,
        .tick_hz = DEFAULT_TICK_HZ,
        .max_clients = DEFAULT_MAX_CLIENTS,
        .max_per_ip = DEFAULT_MAX_PER_IP,
        .connect_rate = DEFAULT_CONNECT_RATE,
        .idle_timeout = default_idle_timeout,
        .negotiation_timeout = default_negotiation_timeout,
        .stall_timeout = default_stall_timeout,
        .input_rate = DEFAULT_INPUT_RATE,
        .input_flood_timeout = default_input_flood_timeout,
        .output_cap = DEFAULT_OUTPUT_CAP,
        .fov_deg = default_fov,
        .look_max = LOOK_TRUECOLOR,
        .seed = 0,
        .log_level = LOG_INFO,
        .threads = default_threads(),
        .proxy_protocol = false,
    };
    struct game_config g;
    game_config_default(&g);
    c->round_time = g.round_time;
}

static const char usage[] =
    "usage: w3d-server [options]\n"
    "\n"
    "Serve the w3d multiplayer raycaster over telnet and SSH: players\n"
    "connect with `telnet HOST 2323` or `ssh -p 2222 HOST` and walk one\n"
    "shared map.\n"
    "\n"
    "  --bind ADDR             listen on ADDR only (default: all IPv6 and\n"
    "                          IPv4 interfaces)\n"
    "  --port N                TCP port, 0 picks a free one (2323)\n"
    "  --ssh-port N            TCP port for SSH, 0 = no SSH (2222)\n"
    "  --host-key FILE         the SSH host key, made (Ed25519, mode 0600)\n"
    "                          if missing; its fingerprint is logged\n"
    "                          (w3d_host_ed25519)\n"
    "  --map FILE              map file (default: the built-in map)\n"
    "  --tick-hz N             simulation ticks per second, 10..1000 (30)\n"
    "  --max-clients N         players at once (1000)\n"
    "  --max-per-ip N          connections at once from one address (IPv6:\n"
    "                          from one /64), 0 = no limit (32)\n"
    "  --connect-rate N        new connections per second from one address,\n"
    "                          bursts of 4N, 0 = no limit (10); 127.0.0.1\n"
    "                          and ::1 are exempt\n"
    "  --idle-timeout S        remove a player after S seconds without a\n"
    "                          key, 0 = never (600)\n"
    "  --negotiation-timeout S close a connection that sends no key, window\n"
    "                          size or terminal type within S seconds,\n"
    "                          0 = never (60)\n"
    "  --stall-timeout S       drop a client whose output makes no progress\n"
    "                          for S seconds (10)\n"
    "  --input-rate N          input bytes per second per client; beyond it\n"
    "                          reading pauses and TCP slows the sender (4096)\n"
    "  --input-flood-timeout S close a client that stays over the input rate\n"
    "                          for S seconds, 0 = never (5)\n"
    "  --output-cap N          bytes of output queued per client beyond one\n"
    "                          frame before it is dropped (65536)\n"
    "  --fov DEG               field of view, between 0 and 180 (60)\n"
    "  --bots N                computer players, 0..1000 (0); each gives\n"
    "                          its place up to a human when the server is\n"
    "                          full\n"
    "  --round S               seconds a round lasts, 10..1000000, or 0 for\n"
    "                          rounds without end (300)\n"
    "  --look NAME             the best look any client gets: seed, ansi16,\n"
    "                          256 or truecolor; each gets the best its\n"
    "                          terminal shows up to it (truecolor)\n"
    "  --seed N                world seed (default: from the clock; logged)\n"
    "  --log-level L           error, warn, info or debug (info)\n"
    "  --threads N             threads that render, encode and send the\n"
    "                          frames, 1..256; the world steps on one\n"
    "                          (default: the online CPUs)\n"
    "  --proxy-protocol        behind a load balancer (HAProxy send-proxy or\n"
    "                          send-proxy-v2): every connection to --port\n"
    "                          must start with a PROXY v1 or v2 header,\n"
    "                          whose client address the logs and the\n"
    "                          per-address limits use; one without is\n"
    "                          closed (off; the SSH port is not affected)\n"
    "  -h, --help              this text\n"
    "  --version               the version\n"
    "\n"
    "Logs go to stderr, one line per event.  SIGINT or SIGTERM restores every\n"
    "client's terminal and exits 0.  Exit status 2: bad flag, bad map or an\n"
    "unusable host key.\n";

static int bad(const char *flag, const char *arg, const char *why)
{
    fprintf(stderr, "w3d-server: %s '%s': %s\n(try --help)\n", flag, arg,
            why);
    return -1;
}

/* Parse a whole decimal integer in [lo, hi]. */
static int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (end == s || *end || errno || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

/* Parse all of s as a number, as strtod() reads one (decimal, exponent, hex,
 * "inf", "nan").  Returns 0, or -1 if s is not one.  Underflow is not an
 * error: 5e-324 is a number, just a small one (strtod sets ERANGE for it,
 * which is why errno is not looked at); overflow gives an infinity, which
 * the caller's range check refuses. */
static int parse_double(const char *s, double *out)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end)
        return -1;
    *out = v;
    return 0;
}

/* Parse a finite number of seconds in [0, hi]. */
static int parse_seconds(const char *s, double hi, double *out)
{
    double v;
    if (parse_double(s, &v) < 0 || !(v >= 0 && v <= hi))
        return -1;
    *out = v;
    return 0;
}

int config_parse(struct config *c, int argc, char **argv)
{
    enum {
        OPT_BIND = 256, OPT_PORT, OPT_SSH_PORT, OPT_HOST_KEY, OPT_MAP, OPT_TICK, OPT_MAX, OPT_PER_IP,
        OPT_CONNECT_RATE,
        OPT_IDLE, OPT_NEGOTIATION, OPT_STALL, OPT_INPUT, OPT_FLOOD,
        OPT_OUTPUT, OPT_FOV, OPT_LOOK, OPT_BOTS, OPT_ROUND,
        OPT_SEED, OPT_LOG, OPT_THREADS, OPT_PROXY, OPT_HELP, OPT_VERSION
    };
    static const struct option longopts[] = {
        {"bind", required_argument, 0, OPT_BIND},
        {"port", required_argument, 0, OPT_PORT},
        {"ssh-port", required_argument, 0, OPT_SSH_PORT},
        {"host-key", required_argument, 0, OPT_HOST_KEY},
        {"map", required_argument, 0, OPT_MAP},
        {"tick-hz", required_argument, 0, OPT_TICK},
        {"max-clients", required_argument, 0, OPT_MAX},
        {"max-per-ip", required_argument, 0, OPT_PER_IP},
        {"connect-rate", required_argument, 0, OPT_CONNECT_RATE},
        {"idle-timeout", required_argument, 0, OPT_IDLE},
        {"negotiation-timeout", required_argument, 0, OPT_NEGOTIATION},
        {"stall-timeout", required_argument, 0, OPT_STALL},
        {"input-rate", required_argument, 0, OPT_INPUT},
        {"input-flood-timeout", required_argument, 0, OPT_FLOOD},
        {"output-cap", required_argument, 0, OPT_OUTPUT},
        {"fov", required_argument, 0, OPT_FOV},
        {"look", required_argument, 0, OPT_LOOK},
        {"bots", required_argument, 0, OPT_BOTS},
        {"round", required_argument, 0, OPT_ROUND},
        {"seed", required_argument, 0, OPT_SEED},
        {"log-level", required_argument, 0, OPT_LOG},
        {"threads", required_argument, 0, OPT_THREADS},
        {"proxy-protocol", no_argument, 0, OPT_PROXY},
        {"help", no_argument, 0, OPT_HELP},
        {"version", no_argument, 0, OPT_VERSION},
        {0, 0, 0, 0},
    };
    static const double max_seconds = 86400.0 * 365;
    const char *flag;
    long v;
    int opt, idx;

    opterr = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, ":h", longopts, &idx)) != -1) {
        flag = argv[optind - 1];
        switch (opt) {
        case OPT_BIND: c->bind = optarg; break;
        case OPT_PORT:
            if (parse_long(optarg, 0, 65535, &v) < 0)
                return bad("--port", optarg, "want 0..65535");
            c->port = (int)v;
            break;
        case OPT_SSH_PORT:
            if (parse_long(optarg, 0, 65535, &v) < 0)
                return bad("--ssh-port", optarg, "want 0..65535");
            c->ssh_port = (int)v;
            break;
        case OPT_HOST_KEY:
            if (!optarg[0])
                return bad("--host-key", optarg, "want a file name");
            c->host_key = optarg;
            break;
        case OPT_MAP: c->map_path = optarg; break;
        case OPT_TICK:
            if (parse_long(optarg, TICK_HZ_MIN, TICK_HZ_MAX, &v) < 0)
                return bad("--tick-hz", optarg, "want 10..1000");
            c->tick_hz = (int)v;
            break;
        case OPT_MAX:
            if (parse_long(optarg, 1, WORLD_CAPACITY_MAX, &v) < 0)
                return bad("--max-clients", optarg, "want 1..65536");
            c->max_clients = (int)v;
            break;
        case OPT_PER_IP:
            if (parse_long(optarg, 0, WORLD_CAPACITY_MAX, &v) < 0)
                return bad("--max-per-ip", optarg, "want 0..65536");
            c->max_per_ip = (int)v;
            break;
        case OPT_CONNECT_RATE:
            if (parse_long(optarg, 0, 1000000, &v) < 0)
                return bad("--connect-rate", optarg, "want 0..1000000");
            c->connect_rate = (int)v;
            break;
        case OPT_IDLE:
            if (parse_seconds(optarg, max_seconds, &c->idle_timeout) < 0)
                return bad("--idle-timeout", optarg,
                           "want seconds >= 0 (at most a year)");
            break;
        case OPT_NEGOTIATION:
            if (parse_seconds(optarg, max_seconds,
                              &c->negotiation_timeout) < 0)
                return bad("--negotiation-timeout", optarg,
                           "want seconds >= 0 (at most a year)");
            break;
        case OPT_STALL:
            if (parse_seconds(optarg, max_seconds, &c->stall_timeout) < 0 ||
                c->stall_timeout <= 0)
                return bad("--stall-timeout", optarg,
                           "want seconds > 0 (at most a year)");
            break;
        case OPT_INPUT:
            if (parse_long(optarg, 1, 1L << 30, &v) < 0)
                return bad("--input-rate", optarg, "want bytes/s >= 1");
            c->input_rate = (int)v;
            break;
        case OPT_FLOOD:
            if (parse_seconds(optarg, max_seconds,
                              &c->input_flood_timeout) < 0)
                return bad("--input-flood-timeout", optarg,
                           "want seconds >= 0 (at most a year)");
            break;
        case OPT_OUTPUT:
            if (parse_long(optarg, OUTPUT_CAP_MIN, 1L << 30, &v) < 0)
                return bad("--output-cap", optarg, "want bytes >= 1024");
            c->output_cap = (int)v;
            break;
        case OPT_FOV: {
            double d;
            if (parse_double(optarg, &d) < 0 || !(d > 0 && d < 180))
                return bad("--fov", optarg, "want degrees between 0 and 180");
            c->fov_deg = d;
            break;
        }
        case OPT_BOTS:
            if (parse_long(optarg, 0, GAME_BOTS_MAX, &v) < 0)
                return bad("--bots", optarg, "want a number from 0 to 1000");
            c->bots = (int)v;
            break;
        case OPT_ROUND: {
            double d;
            if (parse_double(optarg, &d) < 0 || !(d == 0 || (d >= 10 &&
                                                           d <= 1e6)))
                return bad("--round", optarg,
                           "want seconds from 10 to 1000000, or 0 (no end)");
            c->round_time = d;
            break;
        }
        case OPT_LOOK:
            if (!look_from_name(optarg, &c->look_max))
                return bad("--look", optarg,
                           "want seed, ansi16, 256 or truecolor");
            break;
        case OPT_SEED: {
            char *end;
            errno = 0;
            unsigned long long s = strtoull(optarg, &end, 10);
            if (end == optarg || *end || errno || optarg[0] == '-')
                return bad("--seed", optarg, "want a whole number >= 0");
            c->seed = s;
            c->seed_set = true;
            break;
        }
        case OPT_LOG: {
            size_t i = 0;
            while (i < LOG_LEVELS && strcmp(optarg, log_level_names[i]) != 0)
                i++;
            if (i == LOG_LEVELS)
                return bad("--log-level", optarg,
                           "want error, warn, info or debug");
            c->log_level = (enum log_level)i;
            break;
        }
        case OPT_THREADS:
            if (parse_long(optarg, 1, SERVER_THREADS_MAX, &v) < 0)
                return bad("--threads", optarg, "want a number from 1 to 256");
            c->threads = (int)v;
            break;
        case OPT_PROXY: c->proxy_protocol = true; break;
        case 'h':
        case OPT_HELP: fputs(usage, stdout); return 1;
        case OPT_VERSION: puts("w3d-server " W3D_VERSION); return 1;
        case ':': return bad(flag, "", "needs a value");
        default: return bad("unknown flag", flag, "not an option");
        }
    }
    if (optind < argc)
        return bad("unexpected argument", argv[optind], "flags only");
    if (c->ssh_port != 0 && c->ssh_port == c->port) {
        char p[8];
        snprintf(p, sizeof p, "%d", c->ssh_port);
        return bad("--ssh-port", p, "the same port as --port");
    }
    return 0;
}
