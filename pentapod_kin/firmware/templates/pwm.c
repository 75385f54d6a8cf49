/* Two-interrupt servo PWM on timer 1 (0.5 us ticks, 20 ms frames).
 *
 * Compare A ends each frame (TOP = OCR1A): the frame interrupt swaps in a
 * schedule built by the main loop and arms compare B for the first gap
 * interrupt. Every edge is an event played by a gap interrupt: first the rise
 * of every pin that has a width at tick RISE_TICK, then the falls. Each gap
 * interrupt is armed LEAD_TICKS before its first event and plays its events
 * by waiting on the counter and writing both ports at each event's own tick;
 * an event less than GROUP_GAP_TICKS after the one before stays in the same
 * interrupt. The rise and every fall leave the same wait loop, so the loop's
 * latency cancels in each pin's high time. */
#include <avr/interrupt.h>
#include <avr/io.h>
#include "firmware.h"

/* The pin map, in one place: channel c drives PORTA bit c for c < 8, else
 * PORTC bit c - 8. Low byte: the PORTA bit, high byte: the PORTC bit. */
static const uint16_t PIN_OF_CHANNEL[N_CH] = {
#define X(c) (1u << (c)) /* bit c of PORTC:PORTA */
    PIN_TABLE
#undef X
};

static schedule_t buffers[2];
static schedule_t *volatile active;
static schedule_t *volatile pending;
static volatile uint8_t next_group;
static volatile uint8_t silent_frames;
static volatile uint8_t went_limp;

void pwm_init(void)
{
    PORTA = 0;
    PORTC = 0;
    DDRA = 0xFF;
    DDRC = 0x7F;
    OCR1A = FRAME_TICKS - 1;
    TCCR1A = 0;
    TCCR1B = _BV(WGM12) | _BV(CS11); /* CTC, TOP = OCR1A, clk / 8 */
    TIMSK1 = _BV(OCIE1A);
}

/* The rise, then the channels with a width sorted, equal widths merged into
 * one event, events closer than GROUP_GAP_TICKS grouped into one gap
 * interrupt. */
static void build(schedule_t *s, const uint16_t *width_us, uint16_t has)
{
    uint8_t order[N_CH];
    uint8_t n = 0;
    uint16_t pins = 0;
    for (uint8_t ch = 0; ch < N_CH; ch++) {
        if (!(has & (1u << ch)))
            continue;
        uint8_t k = n++;
        while (k > 0 && width_us[order[k - 1]] > width_us[ch]) {
            order[k] = order[k - 1];
            k--;
        }
        order[k] = ch;
        pins |= PIN_OF_CHANNEL[ch];
    }
    s->group[0].compare = RISE_TICK - LEAD_TICKS;
    s->group[0].first = 0;
    s->group[0].count = 1;
    s->event[0].tick_lo = RISE_TICK;
    s->event[0].port_a = (uint8_t)pins;
    s->event[0].port_c = (uint8_t)(pins >> 8);
    uint8_t events = 1, groups = 1;
    uint16_t last = RISE_TICK;
    for (uint8_t k = 0; k < n; k++) {
        pins &= ~PIN_OF_CHANNEL[order[k]];
        uint16_t tick = RISE_TICK + 2u * width_us[order[k]];
        if (events > 1 && tick == last) {
            events--; /* same tick: one event lowers both */
        } else {
            if (tick - last >= GROUP_GAP_TICKS) {
                s->group[groups].compare = tick - LEAD_TICKS;
                s->group[groups].first = events;
                s->group[groups].count = 0;
                groups++;
            }
            s->group[groups - 1].count++;
        }
        s->event[events].tick_lo = (uint8_t)tick;
        s->event[events].port_a = (uint8_t)pins;
        s->event[events].port_c = (uint8_t)(pins >> 8);
        events++;
        last = tick;
    }
    s->n_groups = n ? groups : 0;
}

void pwm_play(const uint16_t *width_us, uint16_t has)
{
    while (pending) {
        /* the frame interrupt has not taken the last one yet */
    }
    schedule_t *s = (active == &buffers[0]) ? &buffers[1] : &buffers[0];
    build(s, width_us, has);
    silent_frames = 0;
    pending = s;
}

uint8_t pwm_take_limp(void)
{
    uint8_t limp = went_limp;
    went_limp = 0;
    return limp;
}

ISR(TIMER1_COMPA_vect)
{
    schedule_t *s = pending;
    if (s) {
        active = s;
        pending = 0;
    } else {
        s = active;
    }
    if (s && silent_frames >= LIMP_FRAMES) {
        active = s = 0; /* servos limp: no more pulses until a new frame */
        went_limp = 1;
    }
    if (silent_frames < 255)
        silent_frames++;
    if (!s || s->n_groups == 0)
        return;
    OCR1B = s->group[0].compare;
    next_group = 0;
    TIFR1 = _BV(OCF1B);
    TIMSK1 |= _BV(OCIE1B);
}

ISR(TIMER1_COMPB_vect)
{
    const schedule_t *s = active;
    uint8_t g = next_group;
    const event_t *e = &s->event[s->group[g].first];
    uint8_t n = s->group[g].count;
    __asm__ volatile("2: ld r24, %a[e]+\n\t"
                     "ld r25, %a[e]+\n\t"
                     "ld r23, %a[e]+\n\t"
                     "1: lds __tmp_reg__, %[tcnt]\n\t"
                     "sub __tmp_reg__, r24\n\t"
                     "brmi 1b\n\t"
                     "out %[pa], r25\n\t"
                     "out %[pc], r23\n\t"
                     "dec %[n]\n\t"
                     "brne 2b\n\t"
                     : [e] "+z"(e), [n] "+r"(n)
                     : [tcnt] "n"(_SFR_MEM_ADDR(TCNT1L)),
                       [pa] "I"(_SFR_IO_ADDR(PORTA)),
                       [pc] "I"(_SFR_IO_ADDR(PORTC))
                     : "r23", "r24", "r25", "memory");
    g++;
    if (g < s->n_groups) {
        OCR1B = s->group[g].compare;
        next_group = g;
    } else {
        TIMSK1 &= ~_BV(OCIE1B);
    }
}
