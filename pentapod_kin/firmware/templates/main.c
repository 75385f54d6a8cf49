/* Entry point: start the servo timer and the serial link, then serve the link. */
#include <avr/interrupt.h>
#include "firmware.h"

int main(void)
{
    pwm_init();
    link_init();
    sei();
    for (;;) {
        link_poll();
    }
}
