/* UART0 of the MPS2 AN386 board (an ARM CMSDK APB UART at 0x40004000):
 * polled, 8 bits, no interrupts. QEMU connects it to its first -serial
 * chardev (covbridge gives it a unix socket). */
#ifndef COV_PIL_UART_H
#define COV_PIL_UART_H

#include <stdint.h>

void cov_uart_init(void);
/* One received byte, or -1 if none is waiting. */
int cov_uart_getc(void);
/* Sends len bytes (waits while the transmit buffer is full). */
void cov_uart_write(const uint8_t *data, int len);
/* Receive overruns seen (a byte arrived before the last was read). */
uint32_t cov_uart_overruns(void);

#endif
