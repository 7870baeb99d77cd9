/* Start-up for the Cortex-M4F firmware on QEMU's mps2-an386: the vector table, the reset handler
 * (FPU on, .data copied, .bss cleared, static constructors), and the few hooks newlib needs. */
#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern int main(void);
extern void exit(int);
extern void __libc_init_array(void);
extern void initialise_monitor_handles(void);

void Reset_Handler(void);
void Fault_Handler(void);

/* A fault spins: the test runs QEMU under `timeout`. */
void Fault_Handler(void) {
  for (;;) {
  }
}

/* Entries as addresses: the first is the initial stack pointer, a data address. */
__attribute__((section(".isr_vector"), used)) static const uintptr_t vector_table[16] = {
    (uintptr_t)&_estack,      /* initial stack pointer */
    (uintptr_t)Reset_Handler, /* reset */
    (uintptr_t)Fault_Handler, /* NMI */
    (uintptr_t)Fault_Handler, /* HardFault */
    (uintptr_t)Fault_Handler, /* MemManage */
    (uintptr_t)Fault_Handler, /* BusFault */
    (uintptr_t)Fault_Handler, /* UsageFault */
    0,
    0,
    0,
    0,                        /* reserved */
    (uintptr_t)Fault_Handler, /* SVCall */
    (uintptr_t)Fault_Handler, /* DebugMonitor */
    0,                        /* reserved */
    (uintptr_t)Fault_Handler, /* PendSV */
    (uintptr_t)Fault_Handler, /* SysTick */
};

void Reset_Handler(void) {
  /* CPACR: full access to CP10 and CP11 (the FPU) before any float instruction. */
  volatile uint32_t* const cpacr = (volatile uint32_t*)0xE000ED88u;
  *cpacr |= (0xFu << 20);
  __asm volatile("dsb\n\tisb" ::: "memory");

  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;

  initialise_monitor_handles(); /* semihosting stdout */
  __libc_init_array();
  exit(main()); /* semihosting SYS_EXIT: main's value is QEMU's exit status */
}

/* -nostartfiles: __libc_init_array calls these. */
void _init(void) {}
void _fini(void) {}
