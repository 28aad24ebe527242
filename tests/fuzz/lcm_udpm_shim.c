/* The real receive path of LCM's udpm provider, driven from bytes: this file
 * compiles the project's patched lcm/lcm_udpm.c (build-deps/lcm/src, as
 * third_party/lcm/build.sh left it) into the fuzz target, with the two
 * system calls of its receive thread replaced: recvmsg() hands it the next
 * datagram of the input (from one of a few senders), select() says that a
 * datagram is waiting while the input has one, and then sends the thread's
 * exit command. Everything between (udp_read_packet, _recv_short_message,
 * _recv_message_fragment, the fragment store, the ring buffer,
 * lcm_udpm_handle and lcm.c's dispatch to the subscribers) is LCM's own
 * code. Before it hands out the next datagram, select() lets
 * lcm_udpm_handle dispatch what the last one completed (the main thread of
 * a real process does that concurrently), so that the harness can check a
 * delivered message against the datagram that completed it.
 *
 * The receive thread runs on the calling thread; its pthread_sigmask (all
 * signals blocked, right for a thread of its own) is left out so that
 * libFuzzer's timeout alarm still reaches it. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/uio.h>

#include "lcm_udpm_shim.h"

static lcm_shim_feed *cur;  /* the input being fed (single-threaded) */

static ssize_t shim_recvmsg(int fd, struct msghdr *msg, int flags)
{
    (void)fd;
    (void)flags;
    if (!cur || cur->next >= cur->n) {
        errno = EAGAIN;
        return -1;
    }
    const lcm_shim_datagram *d = &cur->d[cur->next];
    cur->last = (int)cur->next;
    cur->next++;
    size_t n = d->len < msg->msg_iov[0].iov_len ? d->len : msg->msg_iov[0].iov_len;
    memcpy(msg->msg_iov[0].iov_base, d->bytes, n);
    struct sockaddr_in from;
    memset(&from, 0, sizeof from);
    from.sin_family = AF_INET;
    from.sin_port = htons((uint16_t)(40000 + d->sender));
    from.sin_addr.s_addr = htonl(0x7f000001);
    memcpy(msg->msg_name, &from, sizeof from);
    msg->msg_namelen = sizeof from;
    msg->msg_controllen = 0; /* no SO_TIMESTAMP: LCM takes the time itself */
    msg->msg_flags = 0;
    return (ssize_t)n;
}

static void shim_dispatch(void);

static int shim_select(int nfds, fd_set *rd, fd_set *wr, fd_set *ex, struct timeval *tv);

#define recvmsg shim_recvmsg
#define select shim_select
#define pthread_sigmask(how, set, old) ((void)(how), (void)(set), (void)(old), 0)
#include "lcm_udpm.c"
#undef recvmsg
#undef select
#undef pthread_sigmask

static lcm_udpm_t *cur_udpm;

static void shim_dispatch(void)
{
    /* what the receive thread queued: at most the message the last
     * datagram completed */
    for (;;) {
        g_static_rec_mutex_lock(&cur_udpm->mutex);
        int empty = lcm_buf_queue_is_empty(cur_udpm->inbufs_filled);
        g_static_rec_mutex_unlock(&cur_udpm->mutex);
        if (empty)
            break;
        if (lcm_udpm_handle(cur_udpm) != 0) {
            fprintf(stderr, "lcm_udpm_shim: lcm_udpm_handle failed\n");
            abort();
        }
    }
}

static int shim_select(int nfds, fd_set *rd, fd_set *wr, fd_set *ex, struct timeval *tv)
{
    (void)nfds;
    (void)wr;
    (void)ex;
    (void)tv;
    shim_dispatch();
    FD_ZERO(rd);
    if (cur && cur->next < cur->n)
        FD_SET(cur_udpm->recvfd, rd);
    else
        FD_SET(cur_udpm->thread_msg_pipe[0], rd); /* the exit command */
    return 1;
}

int lcm_shim_run(lcm_t *parent, lcm_shim_feed *feed)
{
    /* the receive side as _setup_recv_parts allocates it, without a socket
     * or a thread */
    lcm_udpm_t *u = calloc(1, sizeof *u);
    if (!u)
        return -1;
    u->lcm = parent;
    u->sendfd = -1;
    u->recvfd = open("/dev/null", O_RDONLY | O_CLOEXEC);
    u->thread_msg_pipe[0] = u->thread_msg_pipe[1] = -1;
    u->udp_low_watermark = 1.0;
    u->kernel_rbuf_sz = 4 << 20; /* no warning about a small kernel buffer */
    if (u->recvfd < 0 || lcm_internal_pipe_create(u->notify_pipe) != 0 ||
        lcm_internal_pipe_create(u->thread_msg_pipe) != 0) {
        perror("lcm_udpm_shim: pipe");
        abort();
    }
    fcntl(u->notify_pipe[1], F_SETFL, O_NONBLOCK);
    fcntl(u->thread_msg_pipe[1], F_SETFL, O_NONBLOCK);
    g_static_rec_mutex_init(&u->mutex);
    g_static_mutex_init(&u->transmit_lock);
    u->frag_bufs = lcm_frag_buf_store_new(MAX_FRAG_BUF_TOTAL_SIZE, MAX_NUM_FRAG_BUFS);
    u->inbufs_empty = lcm_buf_queue_new();
    u->inbufs_filled = lcm_buf_queue_new();
    u->ringbuf = lcm_ringbuf_new(LCM_RINGBUF_SIZE);
    /* _setup_recv_parts starts with LCM_DEFAULT_RECV_BUFS (2000) buffer
     * structs; 16 keep an input's set-up cheap, and should they run out,
     * lcm_buf_allocate_data adds 2000 as it does in a real process */
    for (int i = 0; i < 16; i++)
        lcm_buf_enqueue(u->inbufs_empty, (lcm_buf_t *)calloc(1, sizeof(lcm_buf_t)));
    u->thread_created = 1; /* lcm_udpm_handle: the receive parts are set up */

    cur = feed;
    cur_udpm = u;
    feed->next = 0;
    feed->last = -1;
    recv_thread(u); /* returns at the exit command, when the input is used up */
    shim_dispatch();
    feed->discarded_bad = u->udp_discarded_bad;
    cur = NULL;
    cur_udpm = NULL;

    u->thread_created = 0; /* no thread to join */
    lcm_udpm_destroy(u);
    return 0;
}
