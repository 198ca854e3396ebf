/*
 * attack.c - an ordinary player's frame rate and the server's resources,
 * before, during and after an attack in the hostile tests (see attack.h).
 */
#include "attack.h"

#include <criterion/criterion.h>

uint64_t attack_frames_while(struct tclient *a, int ms, attack_step_fn *step,
                             void *ctx)
{
    uint64_t f0 = a->frames;
    int64_t end = tclient_now_ms() + ms;
    while (tclient_now_ms() < end) {
        tclient_send_str(a, "d");
        if (step)
            step(ctx, tclient_now_ms());
        tclient_pump(a, 33);
    }
    cr_assert_not(a->closed, "the server closed A");
    return a->frames - f0;
}

void attack_assert_rate_held(uint64_t alone, uint64_t attacked,
                             const char *what)
{
    cr_assert_gt(alone, 10, "A's baseline is only %llu frames",
                 (unsigned long long)alone);
    cr_assert_geq(attacked * 10, alone * 7,
                  "%s: A got %llu frames, %llu alone", what,
                  (unsigned long long)attacked, (unsigned long long)alone);
}

struct attack_usage attack_usage_now(const struct tserver *s)
{
    struct attack_usage u = {tserver_fds(s), tserver_rss_kib(s)};
    return u;
}

void attack_assert_recovered(const struct tserver *s, struct tclient *a,
                             struct attack_usage u0)
{
    int64_t end = tclient_now_ms() + 8000;
    int fds;
    while ((fds = tserver_fds(s)) != u0.fds && tclient_now_ms() < end)
        attack_frames_while(a, 100, NULL, NULL);
    cr_assert_eq(fds, u0.fds, "descriptors: %d before, %d after", u0.fds,
                 fds);
#ifndef __SANITIZE_ADDRESS__
    long rss = tserver_rss_kib(s);
    cr_assert_lt(rss - u0.rss, ATTACK_RSS_SLACK_KIB,
                 "RSS grew from %ld to %ld KiB", u0.rss, rss);
#endif
}

void attack_join(const struct tserver *s, struct tclient *a)
{
    cr_assert_eq(tclient_connect(a, s->port, TCLIENT_TELNET, 80, 24, 0), 0);
    cr_assert(tclient_wait_text(a, "Online=1", 5000), "A got no frame");
}

uint64_t attack_join_and_measure(const struct tserver *s, struct tclient *a,
                                 struct attack_usage *u0)
{
    attack_join(s, a);
    *u0 = attack_usage_now(s);
    return attack_frames_while(a, ATTACK_MEASURE_MS, NULL, NULL);
}

void attack_leave_recovered(const struct tserver *s, struct tclient *a,
                            struct attack_usage u0, void (*stop)(void))
{
    attack_assert_recovered(s, a, u0);
    tclient_close(a);
    stop();
}

bool attack_wait_log_count(struct tserver *s, struct tclient *a,
                           const char *needle, size_t from, int want,
                           int timeout_ms)
{
    int64_t end = tclient_now_ms() + timeout_ms;
    for (;;) {
        tserver_read_log(s);
        if (tserver_count_log(s, needle, from) >= want)
            return true;
        if (tclient_now_ms() >= end)
            return false;
        attack_frames_while(a, 100, NULL, NULL);
    }
}
