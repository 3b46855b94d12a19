/*
 * main.c - the Robutt image for STM32F4: board bring-up, then the main
 * loop. All decisions are in the portable firmware/app/rb_app.c; this file
 * only wires the board to it.
 */
#include <stddef.h>
#include <stdint.h>

#include "bxcan.h"
#include "board.h"
#include "board_can.h"
#include "flash.h"
#include "rb_app.h"
#include "rb_kb_binder.h"
#include "rb_kb_image.h"
#include "rb_kb_store.h"
#include "robutt_robot.h"

static rb_bxcan_t can1;
static rb_kb_image_t kb_image; /* the knowledge, bound from its image in flash */
static rb_can_port_t can1_port;
static rb_app_t app;
/* knowledge download (issue 18): two slots in flash sectors 6 and 7 */
static rb_kb_binder_t binder;
static const rb_kb_store_cfg_t store_cfg = { &rb_f4_flash, RB_F4_FLASH_SECTOR_SIZE, rb_kb_binder_bind, &binder };
static rb_kb_store_t store;
static rb_app_download_t download;

void rb_systick_handler(void);
void rb_can1_rx0_handler(void);
void rb_can1_rx1_handler(void);

void rb_systick_handler(void)
{
    rb_board_systick_tick();
}

void rb_can1_rx0_handler(void)
{
    (void)rb_bxcan_isr(&can1, 0u);
}

void rb_can1_rx1_handler(void)
{
    (void)rb_bxcan_isr(&can1, 1u);
}

/* Watchdog timeout: RB_BOARD_WDG_MS, but never less than 3 control periods
 * with the slowest LSI (0.68 x nominal), so a healthy loop is never reset. */
static uint32_t watchdog_ms(uint32_t period_ms)
{
    uint32_t need = (3u * period_ms * 100u) / 68u + 1u;
    uint32_t ms = need > RB_BOARD_WDG_MS ? need : RB_BOARD_WDG_MS;
    return ms > 4095u ? 4095u : ms;
}

int main(void)
{
    rb_clock_t clk;
    uint8_t after_wdg = rb_board_reset_was_watchdog();
    /* HSE failure leaves the board on HSI: slower, but still correct. */
    (void)rb_board_clock_init(&clk);
    (void)rb_board_systick_start(clk.sysclk_hz);
    (void)rb_board_can_pins();
    /* The knowledge and the robot come from one image (docs/knowledge-image.md):
     * an image that does not bind leaves the drives never enabled. */
    rb_status_t st = rb_kb_bind(rb_kb_default_image, rb_kb_default_image_len, &kb_image);
    if (st == RB_OK && kb_image.robot == NULL) {
        st = RB_ERR_IMG_ROBOT;
    }
    if (st == RB_OK) {
        st = rb_bxcan_init(&can1, CAN1, clk.apb1_hz, rb_board_can_bitrate(),
                           RB_ENVLINK_FILTER_ID, RB_ENVLINK_FILTER_MASK);
    }
    if (st == RB_OK) {
        st = rb_bxcan_port(&can1, &can1_port);
    }
    if (st == RB_OK) {
        (void)rb_board_can_irq_enable();
        st = rb_app_init(&app, &kb_image.kb, kb_image.robot, &can1_port, after_wdg, rb_board_now_ms());
    }
    /* The slots: boot takes the newest that binds. Any failure here leaves
     * the compiled-in knowledge driving, without the download path. */
    if (st == RB_OK && rb_kb_binder_init(&binder, kb_image.robot) == RB_OK) {
        if (rb_kb_store_init(&store, &store_cfg) == RB_OK) {
            (void)rb_app_attach_download(&app, &download, &store, &binder, &kb_image.kb);
        }
    }
    /* The watchdog starts even when init failed: then it is never fed and
     * resets the board, which retries (with the drives never enabled). */
    (void)rb_iwdg_start(watchdog_ms(kb_image.robot != NULL ? kb_image.robot->control_period_ms
                                                           : RB_ROBOT_CONTROL_PERIOD_MS));

    /* The one unbounded loop of the firmware: the control loop itself. */
    for (;;) {
        uint32_t now = rb_board_now_ms();
        if (st == RB_OK) {
            (void)rb_app_run(&app, now);
            if (rb_app_healthy(&app, now) != 0u) {
                (void)rb_iwdg_feed();
            }
        }
        rb_board_wait(); /* until the next SysTick or CAN interrupt */
    }
}
