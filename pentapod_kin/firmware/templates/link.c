/* USART0 at 115200 baud 8N1, received by interrupt, and the two frames.
 *
 * Pulse frame: A5 50, N_CH, seq (u16), N_CH x u16 widths in us, CRC.
 * Foot frame:  A5 46, N_LEGS, seq (u16), N_LEGS x 3 float32 body-frame feet
 *              in metres, CRC.
 * Little-endian; CRC-16/CCITT-FALSE of the bytes from the count to the last
 * payload byte. Both frames share one sequence rule: after the first
 * accepted frame (or a limp silence) a frame is taken only when
 * (seq - last) mod 65536 is in 1..32767. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include <string.h>
#include "firmware.h"

#define SYNC0 0xA5u
#define SYNC_PULSE 0x50u
#define SYNC_FOOT 0x46u
#define PULSE_SIZE (7u + 2u * N_CH)
#define FOOT_SIZE (7u + 12u * N_LEGS)
#define FRAME_MAX (PULSE_SIZE > FOOT_SIZE ? PULSE_SIZE : FOOT_SIZE)

link_counts_t link_counts;

static volatile uint8_t ring[256];
static volatile uint8_t ring_head;
static volatile uint8_t ring_tail;

static uint8_t frame[FRAME_MAX];
static uint8_t have;
static uint8_t in_session;
static uint16_t last_seq;
static uint16_t width_us[N_CH];
static uint16_t has_width;

void link_init(void)
{
    UCSR0A = _BV(U2X0); /* first: the baud rate follows UBRR0 with it */
    UBRR0 = 16;         /* 16 MHz / (8 * 17) = 117647 baud, 2.1 % from 115200 */
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00); /* 8N1 */
    UCSR0B = _BV(RXEN0) | _BV(RXCIE0);
}

ISR(USART0_RX_vect)
{
    uint8_t byte = UDR0;
    uint8_t head = ring_head;
    if ((uint8_t)(head + 1) == ring_tail) {
        link_counts.overrun++;
        return;
    }
    ring[head] = byte;
    ring_head = head + 1;
}

static uint16_t crc16(const uint8_t *p, uint8_t n)
{
    uint16_t crc = 0xFFFF;
    while (n--) {
        crc ^= (uint16_t)(*p++) << 8;
        for (uint8_t b = 0; b < 8; b++)
            crc = (crc & 0x8000) ? (uint16_t)((crc << 1) ^ 0x1021) : (uint16_t)(crc << 1);
    }
    return crc;
}

static uint16_t u16_at(const uint8_t *p)
{
    return (uint16_t)p[0] | ((uint16_t)p[1] << 8);
}

/* 1 when seq is newer than the last accepted one (any seq opens a session). */
static uint8_t seq_ok(uint16_t seq)
{
    if (in_session) {
        uint16_t ahead = seq - last_seq;
        if (ahead == 0) {
            link_counts.repeated++;
            return 0;
        }
        if (ahead >= 0x8000u) {
            link_counts.stale++;
            return 0;
        }
    }
    return 1;
}

static void accept(uint16_t seq)
{
    in_session = 1;
    last_seq = seq;
    link_counts.accepted++;
}

static void pulse_frame(void)
{
    uint16_t w[N_CH];
    for (uint8_t c = 0; c < N_CH; c++) {
        w[c] = u16_at(&frame[5 + 2 * c]);
        if (w[c] < PULSE_LO[c] || w[c] > PULSE_HI[c]) {
            link_counts.out_of_range++;
            return;
        }
    }
    if (!seq_ok(u16_at(&frame[3])))
        return;
    accept(u16_at(&frame[3]));
    memcpy(width_us, w, sizeof w);
    has_width = (1u << N_CH) - 1;
    pwm_play(width_us, has_width);
}

static void foot_frame(void)
{
    uint16_t seq = u16_at(&frame[3]);
    if (!seq_ok(seq))
        return;
    accept(seq);
    uint8_t refused = 0;
    for (uint8_t leg = 0; leg < N_LEGS; leg++) {
        float p[3], q[3];
        memcpy(p, &frame[5 + 12 * leg], sizeof p);
        GPIOR0 = 1; /* marks for the emulator: one leg's solve */
        uint8_t ok = ik_solve(leg, p[0], p[1], p[2], q);
        GPIOR0 = 2;
        if (!ok) {
            refused = 1;
            continue;
        }
        for (uint8_t j = 0; j < 3; j++) {
            uint8_t c = CHANNEL_OF_JOINT[leg][j];
            float us = SERVO_GAIN[c] * q[j] + SERVO_BIAS[c];
            float lo = (float)PULSE_LO[c], hi = (float)PULSE_HI[c];
            us = us < lo ? lo : (us > hi ? hi : us);
            width_us[c] = (uint16_t)(us + 0.5f);
            has_width |= 1u << c;
        }
    }
    if (refused)
        link_counts.refused_legs++;
    pwm_play(width_us, has_width);
}

/* Length of the frame that starts at frame[0], 0 while unknown, 1 if not one. */
static uint8_t frame_size(void)
{
    if (frame[0] != SYNC0)
        return 1;
    if (have < 3)
        return 0;
    if (frame[1] == SYNC_PULSE && frame[2] == N_CH)
        return PULSE_SIZE;
    if (frame[1] == SYNC_FOOT && frame[2] == N_LEGS)
        return FOOT_SIZE;
    link_counts.bad_count++;
    return 1;
}

/* Take the bytes received so far; act on each whole valid frame. */
void link_poll(void)
{
    if (pwm_take_limp()) {
        in_session = 0;
        has_width = 0;
    }
    while (ring_tail != ring_head) {
        frame[have++] = ring[ring_tail++];
        for (;;) {
            uint8_t size = have ? frame_size() : 0;
            if (size == 0 || size > have)
                break;
            if (size == 1) {
                if (frame[0] != SYNC0)
                    link_counts.garbage_bytes++;
            } else if (crc16(&frame[2], size - 4) != u16_at(&frame[size - 2])) {
                link_counts.bad_crc++;
                size = 1;
            } else {
                if (frame[1] == SYNC_PULSE)
                    pulse_frame();
                else
                    foot_frame();
            }
            have -= size;
            memmove(frame, &frame[size], have);
        }
    }
}
