/* pair_exec.c - persistent worker thread running the second of two jobs (see pair_exec.h).
 *
 * The caller posts job b, runs job a, and then runs b itself if the worker has not picked it
 * up yet. On a loaded machine the worker may wait milliseconds for a core after being woken;
 * the caller then does not wait for it. A job is claimed under the mutex, so exactly one
 * thread runs it; the jobs write disjoint memory, so results do not depend on which one. */
#include "pair_exec.h"

#include <pthread.h>
#include <stdlib.h>

struct pair_exec {
    pthread_t thread;
    pthread_mutex_t mu;
    pthread_cond_t cv_job, cv_done;
    gpdm_job_fn job;
    void *arg;
    unsigned long posted, claimed, finished;
    int quit;
};

static void *pair_exec_main(void *p)
{
    pair_exec *pe = p;
    pthread_mutex_lock(&pe->mu);
    for (;;) {
        while (!pe->quit && pe->posted == pe->claimed)
            pthread_cond_wait(&pe->cv_job, &pe->mu);
        if (pe->quit)
            break;
        pe->claimed++;
        gpdm_job_fn job = pe->job;
        void *arg = pe->arg;
        pthread_mutex_unlock(&pe->mu);
        job(arg);
        pthread_mutex_lock(&pe->mu);
        pe->finished++;
        pthread_cond_signal(&pe->cv_done);
    }
    pthread_mutex_unlock(&pe->mu);
    return NULL;
}

static void pair_exec_run2(void *ctx, gpdm_job_fn a, void *arg_a, gpdm_job_fn b, void *arg_b)
{
    pair_exec *pe = ctx;
    pthread_mutex_lock(&pe->mu);
    pe->job = b;
    pe->arg = arg_b;
    pe->posted++;
    pthread_cond_signal(&pe->cv_job);
    pthread_mutex_unlock(&pe->mu);
    a(arg_a);
    pthread_mutex_lock(&pe->mu);
    if (pe->claimed != pe->posted) {
        /* The worker has not started b: run it here rather than wait for it. */
        pe->claimed++;
        pthread_mutex_unlock(&pe->mu);
        b(arg_b);
        pthread_mutex_lock(&pe->mu);
        pe->finished++;
    }
    while (pe->finished != pe->posted)
        pthread_cond_wait(&pe->cv_done, &pe->mu);
    pthread_mutex_unlock(&pe->mu);
}

pair_exec *pair_exec_create(void)
{
    pair_exec *pe = calloc(1, sizeof *pe);
    if (!pe)
        return NULL;
    pthread_mutex_init(&pe->mu, NULL);
    pthread_cond_init(&pe->cv_job, NULL);
    pthread_cond_init(&pe->cv_done, NULL);
    if (pthread_create(&pe->thread, NULL, pair_exec_main, pe) != 0) {
        pthread_mutex_destroy(&pe->mu);
        pthread_cond_destroy(&pe->cv_job);
        pthread_cond_destroy(&pe->cv_done);
        free(pe);
        return NULL;
    }
    return pe;
}

void pair_exec_destroy(pair_exec *pe)
{
    if (!pe)
        return;
    pthread_mutex_lock(&pe->mu);
    pe->quit = 1;
    pthread_cond_signal(&pe->cv_job);
    pthread_mutex_unlock(&pe->mu);
    pthread_join(pe->thread, NULL);
    pthread_mutex_destroy(&pe->mu);
    pthread_cond_destroy(&pe->cv_job);
    pthread_cond_destroy(&pe->cv_done);
    free(pe);
}

void pair_exec_bind(pair_exec *pe, gpdm_exec *out)
{
    out->run2 = pair_exec_run2;
    out->ctx = pe;
}
