#include "qtr_rc.h"

#include <Arduino.h>

#include "config.h"
#include "pins.h"
#include "tables.h"

static const uint8_t PINS[QTR_SENSORS] = {PIN_QTR_FRONT_LEFT, PIN_QTR_FRONT_RIGHT,
                                          PIN_QTR_SIDE_LEFT, PIN_QTR_SIDE_RIGHT};

void qtr_begin(void)
{
    pinMode(PIN_QTR_EMITTERS, OUTPUT);
    digitalWrite(PIN_QTR_EMITTERS, HIGH);
}

/* How many passes of the timing loop between two encoder polls: a pass takes about 6 us, so
 * the encoders are polled every 50 us or so (an encoder division passes in 12 ms at full
 * speed), and a pass with a poll would add its 10 us to every td. */
#define QTR_PASSES_PER_POLL 8

/* All four decays timed together, up to the timeout. The lines are released and read through
 * their port registers (digitalRead and pinMode take 3 to 5 us each, which would add 30 us
 * to every td), the clock starting as they are released. */
static void read_decays(uint16_t td_us[QTR_SENSORS], void (*poll)(void))
{
    volatile uint8_t *in[QTR_SENSORS], *mode[QTR_SENSORS], *out[QTR_SENSORS];
    uint8_t mask[QTR_SENSORS];
    uint8_t i, pending = 0, passes = 0, sreg;
    uint32_t start, elapsed = 0;
    for (i = 0; i < QTR_SENSORS; i++) {
        uint8_t port = digitalPinToPort(PINS[i]);
        in[i] = portInputRegister(port);
        mode[i] = portModeRegister(port);
        out[i] = portOutputRegister(port);
        mask[i] = digitalPinToBitMask(PINS[i]);
        td_us[i] = MB_QTR_TIMEOUT_US;
        pinMode(PINS[i], OUTPUT);
        digitalWrite(PINS[i], HIGH);
    }
    delayMicroseconds(QTR_CHARGE_US);
    sreg = SREG;
    cli();
    for (i = 0; i < QTR_SENSORS; i++) {
        *mode[i] &= (uint8_t)~mask[i]; /* release: the capacitor discharges through the sensor */
        *out[i] &= (uint8_t)~mask[i];  /* no pull-up */
        pending |= (uint8_t)(1u << i);
    }
    SREG = sreg;
    start = micros();
    while (pending && elapsed < MB_QTR_TIMEOUT_US) {
        elapsed = micros() - start;
        for (i = 0; i < QTR_SENSORS; i++) {
            if ((pending & (1u << i)) && !(*in[i] & mask[i])) {
                td_us[i] = (uint16_t)(elapsed < MB_QTR_TIMEOUT_US ? elapsed : MB_QTR_TIMEOUT_US);
                pending &= (uint8_t)~(1u << i);
            }
        }
        if (++passes == QTR_PASSES_PER_POLL) {
            passes = 0;
            poll();
        }
    }
}

void qtr_read(uint16_t td_us[QTR_SENSORS], void (*poll)(void))
{
    read_decays(td_us, poll);
#if MB_QTR_EMITTERS_OFF
    {
        uint16_t off_us[QTR_SENSORS];
        uint8_t i;
        digitalWrite(PIN_QTR_EMITTERS, LOW);
        read_decays(off_us, poll);
        digitalWrite(PIN_QTR_EMITTERS, HIGH);
        for (i = 0; i < QTR_SENSORS; i++) {
            /* 1/td = 1/on - 1/off, so td = on * off / (off - on); no reflected light left
             * (off <= on) reads as the timeout. */
            uint32_t on = td_us[i], off = off_us[i];
            uint32_t td = off > on ? on * off / (off - on) : MB_QTR_TIMEOUT_US;
            td_us[i] = (uint16_t)(td < MB_QTR_TIMEOUT_US ? td : MB_QTR_TIMEOUT_US);
        }
    }
#endif
}
