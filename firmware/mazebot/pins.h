/* The robot's wiring, all in one place (Arduino UNO pin numbers).
 *
 * Motors: two L293D halves (section 3.3): PWM on 9 and 10 (timer 1, about 490 Hz, duty
 * 0..255), direction on 12 and 13 (rd 1 forward, "clockwise"). Encoders: single-channel
 * optical, polled in the main loop. Reflective sensors: QTR-RC style, one I/O pin each, the
 * emitters switched together. Magnetometer: HMC5883L on I2C (A4 SDA, A5 SCL). HC-05:
 * the hardware serial port (0 RX, 1 TX). */
#ifndef MB_PINS_H
#define MB_PINS_H

#define PIN_PWM_LEFT 9
#define PIN_PWM_RIGHT 10
#define PIN_DIR_LEFT 12
#define PIN_DIR_RIGHT 13

#define PIN_ENCODER_LEFT 2
#define PIN_ENCODER_RIGHT 3

/* In mb_frame_t.td_us order: front_left, front_right, side_left, side_right. */
#define PIN_QTR_FRONT_LEFT A0
#define PIN_QTR_FRONT_RIGHT A1
#define PIN_QTR_SIDE_LEFT A2
#define PIN_QTR_SIDE_RIGHT A3
#define PIN_QTR_EMITTERS 11 /* high: IR emitters on */

#endif
