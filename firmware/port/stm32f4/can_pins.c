/*
 * can_pins.c - CAN1 clock, pins (alternate function 9) and NVIC lines.
 */
#include "board.h"

#include "stm32f4_regs.h"

#if RB_BOARD_CAN_PINS == 1
#define CAN_GPIO GPIOB
#define CAN_GPIO_EN RCC_AHB1ENR_GPIOBEN
#define CAN_RX_PIN 8u
#define CAN_TX_PIN 9u
#elif RB_BOARD_CAN_PINS == 2
#define CAN_GPIO GPIOA
#define CAN_GPIO_EN RCC_AHB1ENR_GPIOAEN
#define CAN_RX_PIN 11u
#define CAN_TX_PIN 12u
#elif RB_BOARD_CAN_PINS == 3
#define CAN_GPIO GPIOD
#define CAN_GPIO_EN RCC_AHB1ENR_GPIODEN
#define CAN_RX_PIN 0u
#define CAN_TX_PIN 1u
#else
#error "RB_BOARD_CAN_PINS must be 1 (PB8/PB9), 2 (PA11/PA12) or 3 (PD0/PD1)"
#endif

static void pin_af(gpio_regs_t *g, uint32_t pin, uint32_t af)
{
    g->MODER = (g->MODER & ~(3u << (2u * pin))) | (GPIO_MODE_AF << (2u * pin));
    g->OSPEEDR = (g->OSPEEDR & ~(3u << (2u * pin))) | (GPIO_SPEED_HIGH << (2u * pin));
    g->AFR[pin >> 3] = (g->AFR[pin >> 3] & ~(0xFu << (4u * (pin & 7u)))) | (af << (4u * (pin & 7u)));
}

rb_status_t rb_board_can_pins(void)
{
    RCC_AHB1ENR |= CAN_GPIO_EN;
    RCC_APB1ENR |= RCC_APB1ENR_CAN1EN;
    /* a clean controller: pulse its reset */
    RCC_APB1RSTR |= RCC_APB1RSTR_CAN1RST;
    RCC_APB1RSTR &= ~RCC_APB1RSTR_CAN1RST;
    pin_af(CAN_GPIO, CAN_RX_PIN, GPIO_AF9_CAN1);
    pin_af(CAN_GPIO, CAN_TX_PIN, GPIO_AF9_CAN1);
    /* RX pulled up: a board without transceiver sees a recessive bus */
    CAN_GPIO->PUPDR = (CAN_GPIO->PUPDR & ~(3u << (2u * CAN_RX_PIN))) | (1u << (2u * CAN_RX_PIN));
    DBGMCU_APB1_FZ |= DBGMCU_APB1_FZ_CAN1;
    return RB_OK;
}

rb_status_t rb_board_can_irq_enable(void)
{
    NVIC_IPR_BYTE(IRQ_CAN1_RX0) = 0x40u; /* above SysTick: the FIFOs are 3 deep */
    NVIC_IPR_BYTE(IRQ_CAN1_RX1) = 0x40u;
    NVIC_ISER(IRQ_CAN1_RX0 / 32u) = 1u << (IRQ_CAN1_RX0 % 32u);
    NVIC_ISER(IRQ_CAN1_RX1 / 32u) = 1u << (IRQ_CAN1_RX1 % 32u);
    return RB_OK;
}
