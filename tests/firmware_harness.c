/* libsimavr harness for the servo firmware's tests and bench.
 *
 *   firmware_harness ELF CYCLES [BYTES_FILE] [POSES_FILE IN OUT LEG OK GO]
 *
 * Runs ELF on an emulated ATmega2560 at 16 MHz for CYCLES cycles. BYTES_FILE
 * holds lines "CYCLE HEX": the bytes of HEX reach USART0 one per byte time
 * (BYTE_CYCLES) from CYCLE on. Prints to stdout:
 *   E cycle channel level    every edge of the 15 servo pins
 *   G cycle value            every write to GPIOR0 (the firmware's marks)
 *   I cycle vector P|R level  timer 1 and USART0 receive interrupts pending, running
 * With POSES_FILE (lines "leg x y z") and the data addresses of the IK
 * bench's variables it feeds one pose per solve and prints
 *   K leg ok theta phi alpha cycles
 * where cycles runs from the GPIOR0 mark 1 to the mark 2 (mark 3: ready). */
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <avr_ioport.h>
#include <avr_uart.h>
#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_interrupts.h>
#include <sim_irq.h>

/* One byte at the firmware's 117647 baud as simavr's UART paces it: 11 bit
 * times of 136 cycles (UBRR 16, U2X), a little slower than the line's 10. */
#define BYTE_CYCLES 1496u
#define GPIOR0_ADDR 0x3E
#define MAX_BYTES (1u << 20)

static avr_t *avr;
static avr_irq_t *uart_in;
static uint64_t *byte_at;
static uint8_t *byte_val;
static size_t n_bytes, next_byte;
static int level[15];

static FILE *poses;
static uint16_t a_in, a_out, a_leg, a_ok, a_go;
static avr_cycle_count_t mark1;
static int pose_leg;
static int in_flight;

static void on_pin(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    int ch = (int)(intptr_t)param;
    if (level[ch] != (int)(value != 0)) {
        level[ch] = value != 0;
        printf("E %" PRIu64 " %d %d\n", (uint64_t)avr->cycle, ch, level[ch]);
    }
}

static void on_interrupt(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    int vector = (int)(intptr_t)param >> 1;
    char what = ((intptr_t)param & 1) ? 'R' : 'P';
    printf("I %" PRIu64 " %d %c %u\n", (uint64_t)avr->cycle, vector, what, value);
}

static int next_pose(void)
{
    float p[3];
    if (fscanf(poses, "%d %f %f %f", &pose_leg, &p[0], &p[1], &p[2]) != 4)
        return 0;
    memcpy(&avr->data[a_in], p, sizeof p);
    avr->data[a_leg] = (uint8_t)pose_leg;
    avr->data[a_go] = 1;
    return 1;
}

static void on_gpior(struct avr_t *a, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)param;
    a->data[addr] = v;
    printf("G %" PRIu64 " %u\n", (uint64_t)a->cycle, v);
    if (!poses)
        return;
    if (v == 1) {
        mark1 = a->cycle;
    } else if (v == 2) {
        mark1 = a->cycle - mark1;
    } else if (v == 3) {
        if (!in_flight) {
            in_flight = 1;
            if (!next_pose())
                a->state = cpu_Done;
            return;
        }
        float q[3];
        memcpy(q, &a->data[a_out], sizeof q);
        printf("K %d %u %.9g %.9g %.9g %" PRIu64 "\n", pose_leg, a->data[a_ok], q[0], q[1],
               q[2], (uint64_t)mark1);
        if (!next_pose())
            a->state = cpu_Done;
    }
}

static avr_cycle_count_t send_byte(struct avr_t *a, avr_cycle_count_t when, void *param)
{
    (void)param;
    (void)when;
    avr_raise_irq(uart_in, byte_val[next_byte++]);
    if (next_byte >= n_bytes)
        return 0;
    avr_cycle_count_t at = byte_at[next_byte];
    return at > a->cycle ? at : a->cycle + 1;
}

static void read_bytes(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        perror(path);
        exit(2);
    }
    byte_at = malloc(MAX_BYTES * sizeof *byte_at);
    byte_val = malloc(MAX_BYTES);
    uint64_t start;
    char hex[8192];
    while (fscanf(f, "%" SCNu64 " %8191s", &start, hex) == 2) {
        uint64_t t = start;
        if (n_bytes && t < byte_at[n_bytes - 1] + BYTE_CYCLES)
            t = byte_at[n_bytes - 1] + BYTE_CYCLES;
        for (size_t i = 0; hex[i] && hex[i + 1] && n_bytes < MAX_BYTES; i += 2) {
            unsigned b;
            sscanf(&hex[i], "%2x", &b);
            byte_at[n_bytes] = t;
            byte_val[n_bytes++] = (uint8_t)b;
            t += BYTE_CYCLES;
        }
    }
    fclose(f);
}

int main(int argc, char **argv)
{
    if (argc != 3 && argc != 4 && argc != 10) {
        fprintf(stderr, "usage: %s ELF CYCLES [BYTES_FILE] [POSES IN OUT LEG OK GO]\n", argv[0]);
        return 2;
    }
    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(argv[1], &fw) != 0) {
        fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    avr = avr_make_mcu_by_name("atmega2560");
    avr_init(avr);
    fw.frequency = 16000000;
    avr_load_firmware(avr, &fw);
    avr->frequency = 16000000;
    avr->log = 0;
    uint64_t end = strtoull(argv[2], NULL, 10);

    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~(uint32_t)AVR_UART_FLAG_POLL_SLEEP;
    flags &= ~(uint32_t)AVR_UART_FLAG_STDIO;
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);

    for (int ch = 0; ch < 15; ch++) {
        char port = ch < 8 ? 'A' : 'C';
        avr_irq_t *pin = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(port), ch < 8 ? ch : ch - 8);
        avr_irq_register_notify(pin, on_pin, (void *)(intptr_t)ch);
    }
    const int vectors[] = {17, 18, 25}; /* TIMER1_COMPA, TIMER1_COMPB, USART0_RX */
    for (int i = 0; i < 3; i++) {
        avr_irq_t *irq = avr_get_interrupt_irq(avr, (uint8_t)vectors[i]);
        avr_irq_register_notify(irq + AVR_INT_IRQ_PENDING, on_interrupt,
                                (void *)(intptr_t)(vectors[i] << 1));
        avr_irq_register_notify(irq + AVR_INT_IRQ_RUNNING, on_interrupt,
                                (void *)(intptr_t)(vectors[i] << 1 | 1));
    }
    avr_register_io_write(avr, GPIOR0_ADDR, on_gpior, NULL);

    if (argc >= 4 && strcmp(argv[3], "-") != 0) {
        read_bytes(argv[3]);
        if (n_bytes)
            avr_cycle_timer_register(avr, byte_at[0], send_byte, NULL);
    }
    if (argc == 10) {
        poses = fopen(argv[4], "r");
        if (!poses) {
            perror(argv[4]);
            return 2;
        }
        a_in = (uint16_t)strtoul(argv[5], NULL, 0);
        a_out = (uint16_t)strtoul(argv[6], NULL, 0);
        a_leg = (uint16_t)strtoul(argv[7], NULL, 0);
        a_ok = (uint16_t)strtoul(argv[8], NULL, 0);
        a_go = (uint16_t)strtoul(argv[9], NULL, 0);
    }
    while (avr->cycle < end) {
        int state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed)
            break;
    }
    printf("C %" PRIu64 " %d\n", (uint64_t)avr->cycle, avr->state);
    return 0;
}
