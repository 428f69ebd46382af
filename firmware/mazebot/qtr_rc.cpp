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

/* All four decays timed together, up to the timeout. */
static void read_decays(uint16_t td_us[QTR_SENSORS], void (*poll)(void))
{
    uint8_t i, pending = 0;
    uint32_t start, elapsed = 0;
    for (i = 0; i < QTR_SENSORS; i++) {
        td_us[i] = MB_QTR_TIMEOUT_US;
        pinMode(PINS[i], OUTPUT);
        digitalWrite(PINS[i], HIGH);
    }
    delayMicroseconds(QTR_CHARGE_US);
    start = micros();
    for (i = 0; i < QTR_SENSORS; i++) {
        pinMode(PINS[i], INPUT); /* release: the capacitor discharges through the sensor */
        pending |= (uint8_t)(1u << i);
    }
    while (pending && elapsed < MB_QTR_TIMEOUT_US) {
        elapsed = micros() - start;
        for (i = 0; i < QTR_SENSORS; i++) {
            if ((pending & (1u << i)) && digitalRead(PINS[i]) == LOW) {
                td_us[i] = (uint16_t)(elapsed < MB_QTR_TIMEOUT_US ? elapsed : MB_QTR_TIMEOUT_US);
                pending &= (uint8_t)~(1u << i);
            }
        }
        poll();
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
