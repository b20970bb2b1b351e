/* Cortex-M7 start-up for QEMU's mps2-an500: vector table, FPU on, .data/.bss, semihosting,
 * constructors, main, exit (main's return value becomes QEMU's exit code). */
#include <stdint.h>
#include <stdlib.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void __libc_init_array(void);
extern void initialise_monitor_handles(void);
extern int main(void);
void SysTick_Handler(void);

/* __libc_init_array calls _init; with -nostartfiles there is no crti.o to provide it. */
void _init(void) {}
void _fini(void) {}

/* A fault (HardFault, MemManage, ...) ends the run at once: semihosting SYS_EXIT with
 * ADP_Stopped_RunTimeErrorUnknown, which QEMU turns into exit code 1, rather than a spin that
 * the simulator would only notice by its timeout. */
static void default_handler(void) {
  register unsigned r0 __asm("r0") = 0x18u;      /* SYS_EXIT */
  register unsigned r1 __asm("r1") = 0x20023u;   /* ADP_Stopped_RunTimeErrorUnknown */
  __asm volatile("bkpt 0xAB" : : "r"(r0), "r"(r1) : "memory");
  for (;;) {
  }
}

void Reset_Handler(void) {
  /* FPU first: CP10 and CP11 full access (CPACR bits 20-23), before any float instruction. */
  volatile uint32_t* cpacr = (volatile uint32_t*)0xE000ED88u;
  *cpacr |= 0xFu << 20;
  __asm volatile("dsb\n isb" ::: "memory");
  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  initialise_monitor_handles();
  __libc_init_array();
  exit(main());
}

__attribute__((section(".isr_vector"), used)) void (*const vector_table[16])(void) = {
    (void (*)(void))(&_estack), Reset_Handler, default_handler, default_handler, /* NMI, HardFault */
    default_handler, default_handler, default_handler, 0, 0, 0, 0,            /* MemManage..reserved */
    default_handler, default_handler, 0, default_handler,                    /* SVC, Debug, -, PendSV */
    SysTick_Handler};
