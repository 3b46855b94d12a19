/*
 * stm32f4_regs.h - the few STM32F4 (F405/F407/F446) and Cortex-M4 core
 * registers the Robutt board code touches, from the reference manual
 * RM0090 / RM0390 and the Cortex-M4 generic user guide. No vendor HAL.
 *
 * Peripherals are structs of volatile uint32_t laid out as in the manual,
 * so that the bxCAN driver can be unit-tested on the host against a plain
 * struct in RAM (tests/target/test_bxcan.c).
 */
#ifndef STM32F4_REGS_H
#define STM32F4_REGS_H

#include <stdint.h>

#define RB_REG32(addr) (*(volatile uint32_t *)(uintptr_t)(addr))

/* ---- RCC (0x40023800) --------------------------------------------------- */
#define RCC_BASE 0x40023800u
#define RCC_CR RB_REG32(RCC_BASE + 0x00u)
#define RCC_PLLCFGR RB_REG32(RCC_BASE + 0x04u)
#define RCC_CFGR RB_REG32(RCC_BASE + 0x08u)
#define RCC_AHB1ENR RB_REG32(RCC_BASE + 0x30u)
#define RCC_APB1RSTR RB_REG32(RCC_BASE + 0x20u)
#define RCC_APB1ENR RB_REG32(RCC_BASE + 0x40u)
#define RCC_CSR RB_REG32(RCC_BASE + 0x74u)

#define RCC_CR_HSION (1u << 0)
#define RCC_CR_HSIRDY (1u << 1)
#define RCC_CR_HSEON (1u << 16)
#define RCC_CR_HSERDY (1u << 17)
#define RCC_CR_PLLON (1u << 24)
#define RCC_CR_PLLRDY (1u << 25)

#define RCC_PLLCFGR_SRC_HSE (1u << 22)
#define RCC_PLLCFGR_VAL(m, n, p, q)                                               \
    ((uint32_t)(m) | ((uint32_t)(n) << 6) | ((((uint32_t)(p) / 2u) - 1u) << 16) | \
     ((uint32_t)(q) << 24))

#define RCC_CFGR_SW_MASK 0x3u
#define RCC_CFGR_SW_HSI 0x0u
#define RCC_CFGR_SW_PLL 0x2u
#define RCC_CFGR_SWS_MASK (0x3u << 2)
#define RCC_CFGR_SWS_PLL (0x2u << 2)
#define RCC_CFGR_HPRE_DIV1 (0x0u << 4)
#define RCC_CFGR_PPRE1_DIV4 (0x5u << 10)
#define RCC_CFGR_PPRE2_DIV2 (0x4u << 13)

#define RCC_AHB1ENR_GPIOAEN (1u << 0)
#define RCC_AHB1ENR_GPIOBEN (1u << 1)
#define RCC_AHB1ENR_GPIODEN (1u << 3)
#define RCC_APB1ENR_CAN1EN (1u << 25)
#define RCC_APB1ENR_PWREN (1u << 28)
#define RCC_APB1RSTR_CAN1RST (1u << 25)

#define RCC_CSR_LSION (1u << 0)
#define RCC_CSR_LSIRDY (1u << 1)
#define RCC_CSR_RMVF (1u << 24)
#define RCC_CSR_IWDGRSTF (1u << 29)

/* ---- FLASH interface (0x40023C00) --------------------------------------- */
#define FLASH_ACR RB_REG32(0x40023C00u)
#define FLASH_ACR_LATENCY_MASK 0xFu
#define FLASH_ACR_PRFTEN (1u << 8)
#define FLASH_ACR_ICEN (1u << 9)
#define FLASH_ACR_DCEN (1u << 10)
#define FLASH_ACR_DCRST (1u << 12)
/* Program / erase (RM0090 3.9): keys, status, control */
#define FLASH_KEYR RB_REG32(0x40023C04u)
#define FLASH_SR RB_REG32(0x40023C0Cu)
#define FLASH_CR RB_REG32(0x40023C10u)
#define FLASH_KEY1 0x45670123u
#define FLASH_KEY2 0xCDEF89ABu
#define FLASH_SR_EOP (1u << 0)
#define FLASH_SR_OPERR (1u << 1)
#define FLASH_SR_WRPERR (1u << 4)
#define FLASH_SR_PGAERR (1u << 5)
#define FLASH_SR_PGPERR (1u << 6)
#define FLASH_SR_PGSERR (1u << 7)
#define FLASH_SR_BSY (1u << 16)
#define FLASH_SR_ERRORS (FLASH_SR_OPERR | FLASH_SR_WRPERR | FLASH_SR_PGAERR | FLASH_SR_PGPERR | FLASH_SR_PGSERR)
#define FLASH_CR_PG (1u << 0)
#define FLASH_CR_SER (1u << 1)
#define FLASH_CR_SNB(n) ((uint32_t)(n) << 3)
#define FLASH_CR_PSIZE_X32 (2u << 8) /* 2.7 to 3.6 V: 32-bit parallelism */
#define FLASH_CR_STRT (1u << 16)
#define FLASH_CR_LOCK (1u << 31)

/* ---- PWR (0x40007000) ---------------------------------------------------- */
#define PWR_CR RB_REG32(0x40007000u)
#define PWR_CR_VOS_SCALE1 (3u << 14) /* F405/F407: bit 14 only; F446: both bits */

/* ---- GPIO ---------------------------------------------------------------- */
typedef struct {
    volatile uint32_t MODER, OTYPER, OSPEEDR, PUPDR, IDR, ODR, BSRR, LCKR, AFR[2];
} gpio_regs_t;
#define GPIOA ((gpio_regs_t *)(uintptr_t)0x40020000u)
#define GPIOB ((gpio_regs_t *)(uintptr_t)0x40020400u)
#define GPIOD ((gpio_regs_t *)(uintptr_t)0x40020C00u)
#define GPIO_MODE_AF 0x2u
#define GPIO_SPEED_HIGH 0x2u
#define GPIO_AF9_CAN1 9u

/* ---- IWDG (0x40003000) --------------------------------------------------- */
#define IWDG_KR RB_REG32(0x40003000u)
#define IWDG_PR RB_REG32(0x40003004u)
#define IWDG_RLR RB_REG32(0x40003008u)
#define IWDG_SR RB_REG32(0x4000300Cu)
#define IWDG_KEY_RELOAD 0xAAAAu
#define IWDG_KEY_ENABLE 0xCCCCu
#define IWDG_KEY_ACCESS 0x5555u
#define IWDG_SR_PVU (1u << 0)
#define IWDG_SR_RVU (1u << 1)

/* ---- Debug MCU: stop the watchdog while the core is halted -------------- */
#define DBGMCU_APB1_FZ RB_REG32(0xE0042008u)
#define DBGMCU_APB1_FZ_IWDG (1u << 12)
#define DBGMCU_APB1_FZ_CAN1 (1u << 25)

/* ---- bxCAN (CAN1 at 0x40006400) ----------------------------------------- */
typedef struct {
    volatile uint32_t TIR, TDTR, TDLR, TDHR;
} bxcan_txmb_t;
typedef struct {
    volatile uint32_t RIR, RDTR, RDLR, RDHR;
} bxcan_rxfifo_t;
typedef struct {
    volatile uint32_t FR1, FR2;
} bxcan_filter_t;
typedef struct {
    volatile uint32_t MCR, MSR, TSR, RF0R, RF1R, IER, ESR, BTR; /* 0x000 .. 0x01C */
    uint32_t reserved0[88];                                     /* 0x020 .. 0x17F */
    bxcan_txmb_t tx[3];                                         /* 0x180 */
    bxcan_rxfifo_t rx[2];                                       /* 0x1B0 */
    uint32_t reserved1[12];                                     /* 0x1D0 .. 0x1FF */
    volatile uint32_t FMR, FM1R;                                /* 0x200, 0x204 */
    uint32_t reserved2;
    volatile uint32_t FS1R;                                     /* 0x20C */
    uint32_t reserved3;
    volatile uint32_t FFA1R;                                    /* 0x214 */
    uint32_t reserved4;
    volatile uint32_t FA1R;                                     /* 0x21C */
    uint32_t reserved5[8];                                      /* 0x220 .. 0x23F */
    bxcan_filter_t filter[28];                                  /* 0x240 */
} bxcan_regs_t;
#define CAN1 ((bxcan_regs_t *)(uintptr_t)0x40006400u)

#define CAN_MCR_INRQ (1u << 0)
#define CAN_MCR_SLEEP (1u << 1)
#define CAN_MCR_TXFP (1u << 2)
#define CAN_MCR_NART (1u << 4)
#define CAN_MCR_ABOM (1u << 6)
#define CAN_MCR_RESET (1u << 15)
#define CAN_MCR_DBF (1u << 16)
#define CAN_MSR_INAK (1u << 0)
#define CAN_MSR_SLAK (1u << 1)
#define CAN_TSR_TME0 (1u << 26)
#define CAN_TSR_TME_ALL (7u << 26)
#define CAN_RFR_FMP_MASK 0x3u
#define CAN_RFR_FULL (1u << 3)
#define CAN_RFR_FOVR (1u << 4)
#define CAN_RFR_RFOM (1u << 5)
#define CAN_IER_FMPIE0 (1u << 1)
#define CAN_IER_FMPIE1 (1u << 4)
#define CAN_ESR_EWGF (1u << 0)
#define CAN_ESR_EPVF (1u << 1)
#define CAN_ESR_BOFF (1u << 2)
#define CAN_FMR_FINIT (1u << 0)
/* TIR / RIR layout: STID 31:21, EXID 31:3 (29 bits), IDE 2, RTR 1, TXRQ 0 */
#define CAN_IR_TXRQ (1u << 0)
#define CAN_IR_RTR (1u << 1)
#define CAN_IR_IDE (1u << 2)

/* ---- Cortex-M4 core ------------------------------------------------------ */
#define SYST_CSR RB_REG32(0xE000E010u)
#define SYST_RVR RB_REG32(0xE000E014u)
#define SYST_CVR RB_REG32(0xE000E018u)
#define SYST_CSR_ENABLE (1u << 0)
#define SYST_CSR_TICKINT (1u << 1)
#define SYST_CSR_CLKSOURCE (1u << 2) /* processor clock */
#define NVIC_ISER(n) RB_REG32(0xE000E100u + 4u * (uint32_t)(n))
#define NVIC_IPR_BYTE(irq) (*(volatile uint8_t *)(uintptr_t)(0xE000E400u + (uint32_t)(irq)))
#define SCB_VTOR RB_REG32(0xE000ED08u)
#define SCB_AIRCR RB_REG32(0xE000ED0Cu)
#define SCB_AIRCR_SYSRESET 0x05FA0004u
#define SCB_SHPR3 RB_REG32(0xE000ED20u)

/* Interrupt numbers used (RM0090 table 61) */
#define IRQ_CAN1_RX0 20u
#define IRQ_CAN1_RX1 21u
#define IRQ_CAN1_SCE 22u
#define STM32F4_N_IRQ 82u /* vector table entries after the 16 core ones */

#endif /* STM32F4_REGS_H */
