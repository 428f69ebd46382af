/* The robot's firmware (build/mazebot.elf) on an emulated ATmega328P at 16 MHz, its pins
 * driven from outside: a shared library against Debian's libsimavr, stepped in lock step
 * by mazebot_lab/backends/simavr.py through ctypes.
 *
 * What it emulates around the chip (pins as in mazebot/pins.h):
 *   encoders   PD2, PD3 (pins 2, 3): each wheel's disc from its rim travel; the caller sets
 *              each wheel's speed, the pin toggles at the cycle its travel crosses a
 *              segment boundary (cycle timers, so edges fall between instructions as on the
 *              real robot, not at the physics step)
 *   QTR-RC     PC0..PC3 (A0..A3): when the firmware releases a line (output -> input) the
 *              line reads high, then falls td_us later; the four td values come from the
 *              caller (a callback at the first release of a read, with the emitters' state,
 *              PB3 / pin 11)
 *   HMC5883L   on TWI at 0x1E: registers 0..12 (configuration A/B, mode, the 6 data bytes
 *              X, Z, Y MSB first, status, identification "H43"), the address pointer's
 *              auto-increment (8 -> 3, 12 -> 0), the gain from configuration B; a read of the
 *              data registers takes a fresh sample of the field from the caller (a callback)
 *   motors     duty of timer 1's OC1A / OC1B (pins 9, 10; a pin not connected to its compare
 *              unit reads as its PORT bit: 0 or 255, as analogWrite does for 0 and 255) and
 *              the direction pins PB4, PB5 (pins 12, 13), read by the caller
 *   UART0      9600 baud 8N1 at the wire: bytes to the firmware enter one byte-time apart
 *              while the UART takes them (XON/XOFF); bytes from it are queued for the caller
 *              (who puts them on the simulated link, or on a pty for a serial client).
 *   probes     a callback when the program counter reaches an address (a function's entry):
 *              the caller reads the firmware's RAM there (mbh_read_ram).
 *
 * Nothing here sleeps: the emulated time advances only through mbh_run. */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <simavr/avr_extint.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_twi.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>
#include <simavr/sim_cycle_timers.h>

#define MBH_VERSION 3
#define F_CPU_HZ 16000000UL
#define QUEUE_BYTES 4096
#define MAX_PROBES 8
#define HMC_ADDRESS 0x1E
#define N_QTR 4

/* ATmega328P data-space addresses */
#define ADDR_PORTB 0x25
#define ADDR_TCCR1A 0x80
#define ADDR_OCR1AL 0x88
#define ADDR_OCR1BL 0x8A
#define COM1A1 7
#define COM1B1 5

enum { MBH_OK = 0, MBH_CRASHED = 1, MBH_DONE = 2 };

typedef void (*mbh_qtr_fn)(void *ctx, uint64_t cycle, int emitters_on, double *td_us);
typedef void (*mbh_mag_fn)(void *ctx, uint64_t cycle, double *flux_uT);
typedef void (*mbh_probe_fn)(void *ctx, uint64_t cycle, int probe);

typedef struct {
    uint8_t data[QUEUE_BYTES];
    size_t head, count;
} queue_t;

struct mbh;

typedef struct {
    struct mbh *h;
    int index;
    avr_irq_t *pin;
    double travel_m; /* signed rim travel at ``since`` (disc phase included) */
    double speed_mps;
    uint64_t since; /* now_cycle() */
    int level;
} wheel_t;

typedef struct {
    struct mbh *h;
    int index;
    avr_irq_t *pin;
    avr_cycle_count_t fall_at;
} qtr_line_t;

typedef struct mbh {
    avr_t *avr;
    uint64_t cycle_base; /* cycles before the last reset (avr_reset zeroes the counter) */
    elf_firmware_t firmware;
    char error[256];
    void *ctx;
    mbh_qtr_fn qtr_fn;
    mbh_mag_fn mag_fn;
    mbh_probe_fn probe_fn;
    /* encoders */
    double segments_per_m;
    wheel_t wheel[2];
    /* QTR */
    qtr_line_t qtr[N_QTR];
    uint8_t last_ddrc;
    double td_us[N_QTR];
    int qtr_batch_open; /* td values taken for the current read */
    uint64_t qtr_reads;
    /* HMC5883L */
    uint8_t hmc_reg[13];
    uint8_t hmc_pointer;
    int hmc_selected, hmc_index;
    uint64_t mag_samples;
    /* UART */
    avr_irq_t *uart_in;
    queue_t to_avr, from_avr;
    int uart_xoff;
    int uart_timer_armed;
    avr_cycle_count_t cycles_per_byte;
    uint64_t dropped_to_avr;
    /* probes */
    uint32_t probe_pc[MAX_PROBES];
    int n_probes;
    uint64_t probe_cycle; /* a probe fires once per arrival, even across mbh_run calls */
} mbh_t;

/* Cycles since power-on, across resets: the caller's time base. */
static uint64_t now_cycle(const mbh_t *h)
{
    return h->cycle_base + h->avr->cycle;
}

static size_t queue_put(queue_t *q, const uint8_t *src, size_t n)
{
    size_t i;
    for (i = 0; i < n && q->count < QUEUE_BYTES; i++) {
        q->data[(q->head + q->count) % QUEUE_BYTES] = src[i];
        q->count++;
    }
    return i;
}

static size_t queue_take(queue_t *q, uint8_t *dst, size_t n)
{
    size_t i;
    for (i = 0; i < n && q->count; i++) {
        dst[i] = q->data[q->head];
        q->head = (q->head + 1) % QUEUE_BYTES;
        q->count--;
    }
    return i;
}

static void no_sleep(avr_t *avr, avr_cycle_count_t how_long)
{
    (void)avr;
    (void)how_long; /* the caller owns time: never wait for the wall clock */
}

static void quiet_logger(avr_t *avr, const int level, const char *format, va_list ap)
{
    (void)avr;
    if (level <= LOG_ERROR) {
        vfprintf(stderr, format, ap);
    }
}

/* ------------------------------------------------------------------------ encoders */

static int wheel_level_at(const wheel_t *w, double travel_m)
{
    return (int)((int64_t)floor(travel_m * w->h->segments_per_m) & 1);
}

static double wheel_travel_at(const wheel_t *w, uint64_t cycle)
{
    return w->travel_m + w->speed_mps * (double)(cycle - w->since) / (double)F_CPU_HZ;
}

static avr_cycle_count_t wheel_edge(avr_t *avr, avr_cycle_count_t when, void *param);

/* Arm the timer for the wheel's next segment boundary from its state at ``since``. */
static void wheel_arm(wheel_t *w)
{
    avr_t *avr = w->h->avr;
    double per_m = w->h->segments_per_m;
    double seg, boundary_m, dt_s;
    avr_cycle_timer_cancel(avr, wheel_edge, w);
    if (w->speed_mps == 0.0) {
        return;
    }
    seg = floor(w->travel_m * per_m);
    boundary_m = (w->speed_mps > 0 ? seg + 1.0 : seg) / per_m;
    dt_s = (boundary_m - w->travel_m) / w->speed_mps;
    if (dt_s < 0) {
        dt_s = 0;
    }
    /* one cycle at least, and past the boundary so the level read there is the new one */
    avr_cycle_timer_register(avr, (avr_cycle_count_t)(dt_s * (double)F_CPU_HZ) + 1, wheel_edge,
                             w);
}

static avr_cycle_count_t wheel_edge(avr_t *avr, avr_cycle_count_t when, void *param)
{
    wheel_t *w = (wheel_t *)param;
    (void)avr;
    (void)when;
    w->travel_m = wheel_travel_at(w, now_cycle(w->h));
    w->since = now_cycle(w->h);
    w->level = wheel_level_at(w, w->travel_m);
    avr_raise_irq(w->pin, (uint32_t)w->level);
    wheel_arm(w);
    return 0;
}

/* ------------------------------------------------------------------------ QTR-RC */

static avr_cycle_count_t qtr_fall(avr_t *avr, avr_cycle_count_t when, void *param)
{
    qtr_line_t *line = (qtr_line_t *)param;
    (void)avr;
    (void)when;
    avr_raise_irq(line->pin, 0);
    return 0;
}

static void qtr_ddr_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
    mbh_t *h = (mbh_t *)param;
    uint8_t ddr = (uint8_t)value;
    int i;
    (void)irq;
    for (i = 0; i < N_QTR; i++) {
        uint8_t bit = (uint8_t)(1u << i);
        qtr_line_t *line = &h->qtr[i];
        if ((ddr & bit) && !(h->last_ddrc & bit)) {
            /* driven again: the next release starts a new read */
            avr_cycle_timer_cancel(h->avr, qtr_fall, line);
            h->qtr_batch_open = 0;
        } else if (!(ddr & bit) && (h->last_ddrc & bit)) {
            double td;
            if (!h->qtr_batch_open) {
                int emitters = (h->avr->data[ADDR_PORTB] >> 3) & 1;
                int k;
                for (k = 0; k < N_QTR; k++) {
                    h->td_us[k] = 2500.0; /* no answer: longer than any timeout */
                }
                if (h->qtr_fn) {
                    h->qtr_fn(h->ctx, now_cycle(h), emitters, h->td_us);
                }
                h->qtr_batch_open = 1;
                h->qtr_reads++;
            }
            td = h->td_us[i] > 0 ? h->td_us[i] : 0;
            avr_raise_irq(line->pin, 1); /* the charged capacitor */
            avr_cycle_timer_cancel(h->avr, qtr_fall, line);
            avr_cycle_timer_register(h->avr, (avr_cycle_count_t)(td * 16.0) + 1, qtr_fall, line);
        }
    }
    h->last_ddrc = ddr;
}

/* ------------------------------------------------------------------------ HMC5883L */

static const int HMC_COUNTS_PER_GAUSS[8] = {1370, 1090, 820, 660, 440, 390, 330, 230};

static void hmc_put_axis(mbh_t *h, int reg, double uT, int counts_per_gauss)
{
    double counts = uT / 100.0 * (double)counts_per_gauss;
    int16_t value;
    if (counts < -2048.0 || counts > 2047.0) {
        value = -4096; /* the register's overflow code */
    } else {
        value = (int16_t)lrint(counts);
    }
    h->hmc_reg[reg] = (uint8_t)((uint16_t)value >> 8);
    h->hmc_reg[reg + 1] = (uint8_t)((uint16_t)value & 0xFF);
}

static void hmc_sample(mbh_t *h)
{
    double flux[3] = {0.0, 0.0, 0.0};
    int gain = HMC_COUNTS_PER_GAUSS[(h->hmc_reg[1] >> 5) & 7];
    if (h->mag_fn) {
        h->mag_fn(h->ctx, now_cycle(h), flux);
    }
    hmc_put_axis(h, 3, flux[0], gain); /* X */
    hmc_put_axis(h, 5, flux[2], gain); /* Z */
    hmc_put_axis(h, 7, flux[1], gain); /* Y */
    h->hmc_reg[9] = 0x01;              /* status: ready */
    h->mag_samples++;
}

static void hmc_advance(mbh_t *h)
{
    if (h->hmc_pointer == 8) {
        h->hmc_pointer = 3;
    } else if (h->hmc_pointer >= 12) {
        h->hmc_pointer = 0;
    } else {
        h->hmc_pointer++;
    }
}

static void hmc_twi_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
    mbh_t *h = (mbh_t *)param;
    avr_twi_msg_irq_t v;
    avr_irq_t *to_avr = avr_io_getirq(h->avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT);
    (void)irq;
    v.u.v = value;
    if (v.u.twi.msg & TWI_COND_STOP) {
        h->hmc_selected = 0;
    }
    if (v.u.twi.msg & TWI_COND_START) {
        h->hmc_selected = 0;
        h->hmc_index = 0;
        if ((v.u.twi.addr >> 1) == HMC_ADDRESS) {
            h->hmc_selected = v.u.twi.addr;
            avr_raise_irq(to_avr, avr_twi_irq_msg(TWI_COND_ACK, h->hmc_selected, 1));
            if ((v.u.twi.addr & 1) && h->hmc_pointer == 3) {
                hmc_sample(h); /* a read of the data registers begins: a fresh sample */
            }
        }
    }
    if (!h->hmc_selected) {
        return;
    }
    if (v.u.twi.msg & TWI_COND_WRITE) {
        avr_raise_irq(to_avr, avr_twi_irq_msg(TWI_COND_ACK, h->hmc_selected, 1));
        if (h->hmc_index == 0) {
            h->hmc_pointer = v.u.twi.data <= 12 ? v.u.twi.data : 0;
        } else {
            if (h->hmc_pointer <= 2) {
                h->hmc_reg[h->hmc_pointer] = v.u.twi.data; /* only A, B, mode are writable */
            }
            hmc_advance(h);
        }
        h->hmc_index++;
    }
    if (v.u.twi.msg & TWI_COND_READ) {
        uint8_t data = h->hmc_reg[h->hmc_pointer];
        avr_raise_irq(to_avr, avr_twi_irq_msg(TWI_COND_READ, h->hmc_selected, data));
        hmc_advance(h);
        h->hmc_index++;
    }
}

/* ------------------------------------------------------------------------ UART */

static avr_cycle_count_t uart_feed(avr_t *avr, avr_cycle_count_t when, void *param);

static void uart_arm(mbh_t *h)
{
    if (!h->uart_timer_armed && h->to_avr.count && !h->uart_xoff) {
        h->uart_timer_armed = 1;
        avr_cycle_timer_register(h->avr, h->cycles_per_byte, uart_feed, h);
    }
}

/* One byte-time after the last, the next byte reaches the UART (the wire's pace). */
static avr_cycle_count_t uart_feed(avr_t *avr, avr_cycle_count_t when, void *param)
{
    mbh_t *h = (mbh_t *)param;
    uint8_t byte;
    (void)avr;
    h->uart_timer_armed = 0;
    if (h->uart_xoff || !queue_take(&h->to_avr, &byte, 1)) {
        return 0;
    }
    avr_raise_irq(h->uart_in, byte);
    if (h->to_avr.count && !h->uart_xoff) {
        h->uart_timer_armed = 1;
        return when + h->cycles_per_byte;
    }
    return 0;
}

static void uart_out_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
    mbh_t *h = (mbh_t *)param;
    uint8_t byte = (uint8_t)value;
    (void)irq;
    queue_put(&h->from_avr, &byte, 1);
}

static void uart_xon_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
    mbh_t *h = (mbh_t *)param;
    (void)irq;
    (void)value;
    h->uart_xoff = 0;
    uart_arm(h);
}

static void uart_xoff_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
    mbh_t *h = (mbh_t *)param;
    (void)irq;
    (void)value;
    h->uart_xoff = 1;
}

/* ------------------------------------------------------------------------ API */

int mbh_version(void)
{
    return MBH_VERSION;
}

const char *mbh_error(mbh_t *h)
{
    return h ? h->error : "no harness";
}

/* What elf_read_firmware allocated (the chip has its own copy of the flash). */
static void free_firmware(elf_firmware_t *f)
{
    uint32_t i;
    for (i = 0; i < f->symbolcount; i++) {
        free(f->symbol[i]);
    }
    free(f->symbol);
    free(f->flash);
    free(f->eeprom);
    free(f->fuse);
    free(f->lockbits);
    memset(f, 0, sizeof(*f));
}

/* Load the firmware; NULL with ``error`` filled on failure. */
mbh_t *mbh_open(const char *elf_path, char *error, size_t error_len)
{
    mbh_t *h = calloc(1, sizeof(*h));
    FILE *saved = stdout;
    int i;
    uint32_t flags = 0;
    if (!h) {
        snprintf(error, error_len, "out of memory");
        return NULL;
    }
    avr_global_logger_set(quiet_logger);
    /* The ELF loader prints what it loads on stdout: keep the caller's stdout clean. */
    fflush(stdout);
    stdout = fopen("/dev/null", "w");
    if (!stdout) {
        stdout = saved;
    }
    if (elf_read_firmware(elf_path, &h->firmware) != 0) {
        if (stdout != saved) {
            fclose(stdout);
        }
        stdout = saved;
        snprintf(error, error_len, "cannot read the firmware %s", elf_path);
        free(h);
        return NULL;
    }
    h->avr = avr_make_mcu_by_name("atmega328p");
    if (!h->avr) {
        if (stdout != saved) {
            fclose(stdout);
        }
        stdout = saved;
        snprintf(error, error_len, "this libsimavr has no atmega328p");
        free_firmware(&h->firmware);
        free(h);
        return NULL;
    }
    avr_init(h->avr);
    h->avr->frequency = F_CPU_HZ;
    avr_load_firmware(h->avr, &h->firmware);
    h->avr->frequency = F_CPU_HZ;
    h->avr->log = LOG_ERROR;
    h->avr->sleep = no_sleep;
    if (stdout != saved) {
        fclose(stdout);
    }
    stdout = saved;

    /* A level-held INT0/INT1 pin (the encoders) otherwise costs a re-check every cycle. */
    avr_extint_set_strict_lvl_trig(h->avr, 0, 0);
    avr_extint_set_strict_lvl_trig(h->avr, 1, 0);

    /* encoders */
    h->segments_per_m = 1.0;
    for (i = 0; i < 2; i++) {
        wheel_t *w = &h->wheel[i];
        w->h = h;
        w->index = i;
        w->pin = avr_io_getirq(h->avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 2 + i);
        avr_raise_irq(w->pin, 0);
    }
    /* QTR lines */
    for (i = 0; i < N_QTR; i++) {
        h->qtr[i].h = h;
        h->qtr[i].index = i;
        h->qtr[i].pin = avr_io_getirq(h->avr, AVR_IOCTL_IOPORT_GETIRQ('C'), i);
        avr_raise_irq(h->qtr[i].pin, 0);
    }
    avr_irq_register_notify(
        avr_io_getirq(h->avr, AVR_IOCTL_IOPORT_GETIRQ('C'), IOPORT_IRQ_DIRECTION_ALL), qtr_ddr_hook,
        h);
    /* HMC5883L */
    h->hmc_reg[0] = 0x10;
    h->hmc_reg[1] = 0x20;
    h->hmc_reg[2] = 0x01;
    h->hmc_reg[10] = 'H';
    h->hmc_reg[11] = '4';
    h->hmc_reg[12] = '3';
    avr_irq_register_notify(avr_io_getirq(h->avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT),
                            hmc_twi_hook, h);
    /* UART0: no console lines, no sleeping while the firmware polls it */
    avr_ioctl(h->avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    h->uart_in = avr_io_getirq(h->avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(h->avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                            uart_out_hook, h);
    avr_irq_register_notify(avr_io_getirq(h->avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON),
                            uart_xon_hook, h);
    avr_irq_register_notify(avr_io_getirq(h->avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF),
                            uart_xoff_hook, h);
    h->cycles_per_byte = F_CPU_HZ * 10 / 9600; /* 8N1 at the HC-05's rate */
    return h;
}

void mbh_close(mbh_t *h)
{
    if (!h) {
        return;
    }
    avr_terminate(h->avr); /* the chip's memories and peripherals */
    free(h->avr);
    free_firmware(&h->firmware);
    free(h);
}

void mbh_set_callbacks(mbh_t *h, void *ctx, mbh_qtr_fn qtr, mbh_mag_fn mag, mbh_probe_fn probe)
{
    h->ctx = ctx;
    h->qtr_fn = qtr;
    h->mag_fn = mag;
    h->probe_fn = probe;
}

/* The link's rate at the wire (bytes to the firmware are paced at 10 bits a byte). */
int mbh_set_baud(mbh_t *h, uint32_t baud)
{
    if (baud < 300 || baud > 1000000) {
        snprintf(h->error, sizeof(h->error), "baud rate %u is outside 300..1000000", baud);
        return -1;
    }
    h->cycles_per_byte = F_CPU_HZ * 10 / baud;
    return 0;
}

/* The disc: ``segments_per_m`` segments per metre of rim travel, each wheel's start phase. */
void mbh_set_encoders(mbh_t *h, double segments_per_m, double travel_left_m,
                      double travel_right_m)
{
    int i;
    h->segments_per_m = segments_per_m;
    for (i = 0; i < 2; i++) {
        wheel_t *w = &h->wheel[i];
        w->travel_m = i == 0 ? travel_left_m : travel_right_m;
        w->since = now_cycle(h);
        w->speed_mps = 0.0;
        w->level = wheel_level_at(w, w->travel_m);
        avr_raise_irq(w->pin, (uint32_t)w->level);
        wheel_arm(w);
    }
}

/* Each wheel's rim speed from now on, m/s (+ forward). */
void mbh_set_wheel_speeds(mbh_t *h, double left_mps, double right_mps)
{
    int i;
    for (i = 0; i < 2; i++) {
        wheel_t *w = &h->wheel[i];
        w->travel_m = wheel_travel_at(w, now_cycle(h));
        w->since = now_cycle(h);
        w->speed_mps = i == 0 ? left_mps : right_mps;
        wheel_arm(w);
    }
}

double mbh_wheel_travel(mbh_t *h, int wheel)
{
    return wheel_travel_at(&h->wheel[wheel & 1], now_cycle(h));
}

/* duty_left, duty_right (0..255), dir_left, dir_right (0/1) as the pins drive them now. */
void mbh_motors(mbh_t *h, uint8_t *out)
{
    uint8_t *d = h->avr->data;
    uint8_t portb = d[ADDR_PORTB];
    uint8_t tccr1a = d[ADDR_TCCR1A];
    out[0] = (tccr1a & (1u << COM1A1)) ? d[ADDR_OCR1AL] : ((portb >> 1) & 1) ? 255 : 0;
    out[1] = (tccr1a & (1u << COM1B1)) ? d[ADDR_OCR1BL] : ((portb >> 2) & 1) ? 255 : 0;
    out[2] = (portb >> 4) & 1;
    out[3] = (portb >> 5) & 1;
}

/* Queue bytes for the firmware's UART; returns how many fitted. */
size_t mbh_uart_write(mbh_t *h, const uint8_t *data, size_t n)
{
    size_t put = queue_put(&h->to_avr, data, n);
    h->dropped_to_avr += n - put;
    uart_arm(h);
    return put;
}

/* Bytes the firmware sent since the last call. */
size_t mbh_uart_read(mbh_t *h, uint8_t *data, size_t n)
{
    return queue_take(&h->from_avr, data, n);
}

size_t mbh_uart_pending(mbh_t *h)
{
    return h->to_avr.count;
}

/* The address of a firmware symbol by exact name (functions: flash byte address; data:
 * 0x800000 + RAM address); 0xFFFFFFFF when absent or not unique. */
uint32_t mbh_symbol(mbh_t *h, const char *name)
{
    uint32_t found = 0xFFFFFFFFu;
    uint32_t i;
    int hits = 0;
    for (i = 0; i < h->firmware.symbolcount; i++) {
        if (strcmp(h->firmware.symbol[i]->symbol, name) == 0) {
            if (hits && h->firmware.symbol[i]->addr == found) {
                continue;
            }
            found = h->firmware.symbol[i]->addr;
            hits++;
        }
    }
    return hits == 1 ? found : 0xFFFFFFFFu;
}

uint32_t mbh_symbol_count(mbh_t *h)
{
    return h->firmware.symbolcount;
}

const char *mbh_symbol_name(mbh_t *h, uint32_t i)
{
    return i < h->firmware.symbolcount ? h->firmware.symbol[i]->symbol : NULL;
}

int mbh_add_probe(mbh_t *h, uint32_t pc)
{
    if (h->n_probes >= MAX_PROBES) {
        snprintf(h->error, sizeof(h->error), "at most %d probes", MAX_PROBES);
        return -1;
    }
    h->probe_pc[h->n_probes] = pc;
    return h->n_probes++;
}

int mbh_read_ram(mbh_t *h, uint32_t addr, uint8_t *out, size_t n)
{
    addr &= 0xFFFF;
    if (addr + n > (uint32_t)h->avr->ramend + 1) {
        snprintf(h->error, sizeof(h->error), "RAM read 0x%x+%zu past the end", addr, n);
        return -1;
    }
    memcpy(out, h->avr->data + addr, n);
    return 0;
}

uint64_t mbh_cycle(mbh_t *h)
{
    return now_cycle(h);
}

/* Run until the cycle counter reaches ``until``; MBH_OK, or MBH_CRASHED / MBH_DONE when the
 * firmware stopped. */
int mbh_run(mbh_t *h, uint64_t until)
{
    avr_t *avr = h->avr;
    int state = avr->state;
    while (now_cycle(h) < until) {
        if (h->n_probes) {
            int i;
            for (i = 0; i < h->n_probes; i++) {
                if (avr->pc == h->probe_pc[i] && h->probe_fn && h->probe_cycle != now_cycle(h)) {
                    h->probe_cycle = now_cycle(h);
                    h->probe_fn(h->ctx, now_cycle(h), i);
                }
            }
        }
        state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed) {
            snprintf(h->error, sizeof(h->error), "the firmware %s at pc 0x%04x, cycle %llu",
                     state == cpu_Done ? "stopped" : "crashed", avr->pc,
                     (unsigned long long)now_cycle(h));
            return state == cpu_Done ? MBH_DONE : MBH_CRASHED;
        }
    }
    return MBH_OK;
}

/* The chip's reset (the robot's reset button, a brown-out): the firmware starts over; the
 * world outside it (encoder discs, the magnetometer's registers, bytes on their way) stays. */
void mbh_reset(mbh_t *h)
{
    int i;
    uint64_t before = now_cycle(h);
    avr_reset(h->avr);
    h->cycle_base = before - h->avr->cycle; /* the counter may restart at 0 */
    for (i = 0; i < N_QTR; i++) {
        avr_cycle_timer_cancel(h->avr, qtr_fall, &h->qtr[i]);
    }
    h->last_ddrc = 0;
    h->qtr_batch_open = 0;
    h->uart_xoff = 0;
    h->uart_timer_armed = 0;
    avr_cycle_timer_cancel(h->avr, uart_feed, h);
    uart_arm(h);
    for (i = 0; i < 2; i++) {
        wheel_t *w = &h->wheel[i];
        w->travel_m = wheel_travel_at(w, before);
        w->since = now_cycle(h);
        /* the reset cleared the PIN register: drive the disc's level again */
        avr_raise_irq(w->pin, (uint32_t)!w->level);
        avr_raise_irq(w->pin, (uint32_t)w->level);
        wheel_arm(w);
    }
}

/* Counters: QTR reads, magnetometer samples, bytes that did not fit the queue. */
void mbh_counters(mbh_t *h, uint64_t *out)
{
    out[0] = h->qtr_reads;
    out[1] = h->mag_samples;
    out[2] = h->dropped_to_avr;
}
