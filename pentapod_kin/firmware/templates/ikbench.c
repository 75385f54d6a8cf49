/* IK bench for the emulator: interrupts off, the host writes one foot into
 * bench_in and bench_leg, sets bench_go; the solve sits between the GPIOR0
 * marks 1 and 2, and mark 3 says bench_out and bench_ok are ready (and, once at the start,
 * that the bench waits for its first foot). */
#include <avr/io.h>
#include "firmware.h"

volatile float bench_in[3];
volatile float bench_out[3];
volatile uint8_t bench_leg;
volatile uint8_t bench_ok;
volatile uint8_t bench_go;

int main(void)
{
    GPIOR0 = 3;
    for (;;) {
        while (!bench_go) {
        }
        bench_go = 0;
        float q[3] = {0.0f, 0.0f, 0.0f};
        float x = bench_in[0], y = bench_in[1], z = bench_in[2];
        uint8_t leg = bench_leg;
        GPIOR0 = 1;
        uint8_t ok = ik_solve(leg, x, y, z, q);
        GPIOR0 = 2;
        for (uint8_t j = 0; j < 3; j++)
            bench_out[j] = q[j];
        bench_ok = ok;
        GPIOR0 = 3;
    }
}
