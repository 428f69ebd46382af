/* Runs an AVR program of golden vectors (vectors_main.c) in simavr and counts the cycles
 * of each control step. Usage: cycles FIRMWARE.elf; prints one JSON line:
 * {"ticks", "mismatches", "first_mismatch", "max_cycles", "mean_cycles", "worst_tick"}. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>

/* Data-space addresses of the general-purpose I/O registers on the ATmega328P. */
#define GPIOR0_ADDR 0x3E
#define GPIOR1_ADDR 0x4A
#define GPIOR2_ADDR 0x4B
#define MAX_CYCLES 2000000000ULL /* a hung program ends here */

static uint64_t step_start, step_max, step_sum;
static long ticks, mismatches, first_mismatch = -1, worst_tick = -1;
static int done;

static void on_step(struct avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)addr;
    (void)param;
    if (v) {
        step_start = avr->cycle;
        return;
    }
    uint64_t cycles = avr->cycle - step_start;
    step_sum += cycles;
    if (cycles > step_max) {
        step_max = cycles;
        worst_tick = ticks;
    }
    ticks++;
}

static void on_mismatch(struct avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)avr;
    (void)addr;
    (void)v;
    (void)param;
    if (first_mismatch < 0) {
        first_mismatch = ticks - 1;
    }
    mismatches++;
}

static void on_done(struct avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)avr;
    (void)addr;
    (void)v;
    (void)param;
    done = 1;
}

int main(int argc, char **argv)
{
    elf_firmware_t firmware = {{0}};
    avr_t *avr;
    int state = cpu_Running;
    if (argc != 2) {
        fprintf(stderr, "usage: %s FIRMWARE.elf\n", argv[0]);
        return 2;
    }
    /* The loader talks on stdout: keep the JSON line alone there. */
    FILE *saved = stdout;
    stdout = stderr;
    if (elf_read_firmware(argv[1], &firmware) != 0) {
        fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    avr = avr_make_mcu_by_name("atmega328p");
    if (!avr) {
        fprintf(stderr, "simavr has no atmega328p\n");
        return 2;
    }
    avr_init(avr);
    avr->frequency = 16000000;
    avr_load_firmware(avr, &firmware);
    avr->log = 0;
    stdout = saved;
    avr_register_io_write(avr, GPIOR0_ADDR, on_step, NULL);
    avr_register_io_write(avr, GPIOR1_ADDR, on_mismatch, NULL);
    avr_register_io_write(avr, GPIOR2_ADDR, on_done, NULL);
    while (!done && state != cpu_Done && state != cpu_Crashed && avr->cycle < MAX_CYCLES) {
        state = avr_run(avr);
    }
    printf("{\"done\": %d, \"ticks\": %ld, \"mismatches\": %ld, \"first_mismatch\": %ld, "
           "\"max_cycles\": %llu, \"mean_cycles\": %.1f, \"worst_tick\": %ld}\n",
           done, ticks, mismatches, first_mismatch, (unsigned long long)step_max,
           ticks ? (double)step_sum / (double)ticks : 0.0, worst_tick);
    return done && mismatches == 0 ? 0 : 1;
}
