/* The four reflective sensors read the Pololu QTR "RC" way: charge each sensor's
 * capacitor through its I/O pin, release the pin, and time the decay until it reads low;
 * td in us, 0..MB_QTR_TIMEOUT_US (a shorter td is more reflection). Owns no timer: it
 * times with micros() and calls ``poll`` while it waits (the encoders). With
 * MB_QTR_EMITTERS_OFF it also reads with the emitters off and removes the ambient
 * current: 1/td = 1/td_on - 1/td_off (the QTR OnAndOff idea against sunlight). */
#ifndef MB_QTR_RC_H
#define MB_QTR_RC_H

#include <stdint.h>

#define QTR_SENSORS 4

void qtr_begin(void);
/* One reading of all four sensors (front_left, front_right, side_left, side_right). */
void qtr_read(uint16_t td_us[QTR_SENSORS], void (*poll)(void));

#endif
