/* covuart-m4: what the serial line costs under QEMU, for bench/pil-uart.py.
 * The MPS2 AN386's five CMSDK APB UARTs, polled as covpil-m4 polls UART0.
 * The first frame on UART0 (3 bytes and a zero) sets the mode: K, the UARTs
 * in use (1-5), and M, the bytes of each answer, as M % 255 + 1 and
 * M / 255 + 1 (no zero in them).
 * Then every zero that arrives on UART u is answered with M bytes on UART
 * u; a 0xFF on UART0 ends the program. So the host times frames into the
 * target (M = 1) and out of it (a 1-byte frame, M large), on one UART or
 * split over K. Not part of a drone: a measuring instrument. */
#include <stdint.h>

#define UARTS 5
static const uint32_t base[UARTS] = {0x40004000u, 0x40005000u, 0x40006000u, 0x40007000u,
                                     0x40009000u};
#define REG(u, off) (*(volatile uint32_t *)(base[u] + (off)))
#define DATA 0x00u
#define STATE 0x04u
#define CTRL 0x08u
#define BAUDDIV 0x10u
#define TXFULL 0x1u
#define RXFULL 0x2u

static int getc_wait(int u)
{
    while (!(REG(u, STATE) & RXFULL)) {
    }
    return (int)(REG(u, DATA) & 0xFFu);
}

static void putc_wait(int u, uint8_t b)
{
    while (REG(u, STATE) & TXFULL) {
    }
    REG(u, DATA) = b;
}

int main(void)
{
    for (int u = 0; u < UARTS; u++) {
        REG(u, CTRL) = 0u;
        REG(u, BAUDDIV) = 16u;
        REG(u, STATE) = 0xCu; /* clear both overrun flags */
        REG(u, CTRL) = 0x3u;  /* TX and RX */
    }
    uint8_t mode[3] = {1, 2, 1};
    for (int n = 0;;) {
        int b = getc_wait(0);
        if (b == 0)
            break;
        if (n < 3)
            mode[n++] = (uint8_t)b;
    }
    const int k = mode[0] >= 1 && mode[0] <= UARTS ? mode[0] : 1;
    const int m = (mode[1] - 1) + 255 * (mode[2] - 1);
    for (;;) {
        for (int u = 0; u < k; u++) {
            if (!(REG(u, STATE) & RXFULL))
                continue;
            const uint32_t b = REG(u, DATA) & 0xFFu;
            if (b == 0xFFu && u == 0)
                return 0;
            if (b == 0u)
                for (int j = 0; j < m; j++)
                    putc_wait(u, 'A');
        }
    }
}
