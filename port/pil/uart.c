/* CMSDK APB UART0 of the MPS2 AN386, polled (uart.h). */
#include "uart.h"

#define UART0_BASE 0x40004000u
#define UART_DATA (*(volatile uint32_t *)(UART0_BASE + 0x00u))
#define UART_STATE (*(volatile uint32_t *)(UART0_BASE + 0x04u))
#define UART_CTRL (*(volatile uint32_t *)(UART0_BASE + 0x08u))
#define UART_BAUDDIV (*(volatile uint32_t *)(UART0_BASE + 0x10u))

#define STATE_TXFULL 0x1u
#define STATE_RXFULL 0x2u
#define STATE_RXOVR 0x8u
#define CTRL_TXEN 0x1u
#define CTRL_RXEN 0x2u

static uint32_t overruns;

void cov_uart_init(void)
{
    UART_CTRL = 0u;
    UART_BAUDDIV = 16u; /* the smallest valid divider: 25 MHz / 16 on silicon */
    UART_STATE = STATE_RXOVR | 0x4u; /* clear both overrun flags */
    UART_CTRL = CTRL_TXEN | CTRL_RXEN;
}

int cov_uart_getc(void)
{
    uint32_t st = UART_STATE;
    if (st & STATE_RXOVR) {
        overruns++;
        UART_STATE = STATE_RXOVR; /* write one to clear */
    }
    if (!(st & STATE_RXFULL))
        return -1;
    return (int)(UART_DATA & 0xFFu);
}

void cov_uart_write(const uint8_t *data, int len)
{
    for (int k = 0; k < len; k++) {
        while (UART_STATE & STATE_TXFULL) {
        }
        UART_DATA = data[k];
    }
}

uint32_t cov_uart_overruns(void)
{
    return overruns;
}
