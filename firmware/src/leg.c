/* The h-bit readings every module shares (leg.h): one definition of the level, of a
 * plausible pattern, of the forward limit and of the packed pattern. */
#include "locomata/leg.h"

uint8_t lm_leg_hbit_level(const lm_leg_feedback *fb)
{
    return (uint8_t)((fb->h1 ? 1u : 0u) + (fb->h2 ? 1u : 0u) + (fb->h3 ? 1u : 0u));
}

bool lm_leg_hbits_plausible(const lm_leg_feedback *fb)
{
    return !((fb->h3 && !fb->h2) || (fb->h2 && !fb->h1));
}

bool lm_leg_at_forward_limit(const lm_leg_feedback *fb)
{
    return !fb->h1 && !fb->h2 && !fb->h3;
}

uint8_t lm_leg_hbit_pattern(const lm_leg_feedback *fb)
{
    return (uint8_t)((fb->h1 ? 1u : 0u) | (fb->h2 ? 2u : 0u) | (fb->h3 ? 4u : 0u));
}
