/* Generated from tools/locomata/data/catalog.json by scripts/gen_catalog_c.py. Do not edit:
 * change the catalog and run `make catalog`. */
#include "locomata/gait_catalog.h"

#include <stddef.h>

/* A build for a part short of flash (-DLM_GAIT_CATALOG_NO_SOURCES: the STM32F042 image,
 * docs/porting.md) leaves the literature references out; `source` is then "". */
#ifdef LM_GAIT_CATALOG_NO_SOURCES
#define SOURCE(s) ""
#else
#define SOURCE(s) s
#endif

static const lm_gait_catalog_entry catalog[] = {
    /* 0: 0000 0001 0000 0100 0000 0010 0000 1000 */
    {"crawl", SOURCE("McGhee 1968, Fig. 1 (a), (b)"),
     {4u, 8u, {0x00u, 0x08u, 0x00u, 0x02u, 0x00u, 0x04u, 0x00u, 0x01u}, {2u, 1u, 2u, 1u, 2u, 1u, 2u, 1u}}},
    /* 1: 0110 1001 */
    {"trot", SOURCE("McGhee 1968, equation (6) (the two-state trot of Hildebrand [4]); durations chosen equal"),
     {4u, 2u, {0x06u, 0x09u}, {1u, 1u}}},
    /* 2: 0000 0110 0000 1001 */
    {"slow_trot", SOURCE("McGhee 1968, equation (7) (the four-state slow trot of Hildebrand [4]); durations chosen equal"),
     {4u, 4u, {0x00u, 0x06u, 0x00u, 0x09u}, {1u, 1u, 1u, 1u}}},
    /* 3: 0001 0101 0100 0110 0010 1010 1000 1001 */
    {"walk", SOURCE("Muybridge, Animals in Motion (1899), the walk, cited in McGhee 1968 (proof of Theorem 6) as a Markov connected gait; formula chosen here: beta = 5/8, phi = 1/2, 3/4, 1/4 (Hildebrand phase 1/4), tau = 8"),
     {4u, 8u, {0x08u, 0x0Au, 0x02u, 0x06u, 0x04u, 0x05u, 0x01u, 0x09u}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 4: 0101 1010 */
    {"pace", SOURCE("Hildebrand [3, 4] and Muybridge [1]: the pace (lateral legs in phase); two-state form, durations chosen equal"),
     {4u, 2u, {0x0Au, 0x05u}, {1u, 1u}}},
    /* 5: 0111 0101 1101 1111 1011 1010 1110 1111 */
    {"rs_run_diagonal_210_lateral_pairs", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x0Eu, 0x0Au, 0x0Bu, 0x0Fu, 0x0Du, 0x05u, 0x07u, 0x0Fu}, {2u, 2u, 2u, 1u, 2u, 2u, 2u, 1u}}},
    /* 6: 0111 1111 1101 1111 1011 1111 1110 1111 */
    {"rs_run_diagonal_10", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x0Eu, 0x0Fu, 0x0Bu, 0x0Fu, 0x0Du, 0x0Fu, 0x07u, 0x0Fu}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 7: 0110 0111 1111 1101 1001 1011 1111 1110 */
    {"rs_run_diagonal_210_diagonal_pairs", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x06u, 0x0Eu, 0x0Fu, 0x0Bu, 0x09u, 0x0Du, 0x0Fu, 0x07u}, {1u, 1u, 2u, 1u, 1u, 1u, 2u, 1u}}},
    /* 8: 0111 0110 1110 1111 1011 1001 1101 1111 */
    {"rs_run_lateral_210_diagonal_pairs", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x0Eu, 0x06u, 0x07u, 0x0Fu, 0x0Du, 0x09u, 0x0Bu, 0x0Fu}, {1u, 1u, 1u, 2u, 1u, 1u, 1u, 2u}}},
    /* 9: 0111 1111 1110 1111 1011 1111 1101 1111 */
    {"rs_run_lateral_10", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x0Eu, 0x0Fu, 0x07u, 0x0Fu, 0x0Du, 0x0Fu, 0x0Bu, 0x0Fu}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 10: 0101 0111 1111 1110 1010 1011 1111 1101 */
    {"rs_run_lateral_210_lateral_pairs", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x0Au, 0x0Eu, 0x0Fu, 0x07u, 0x05u, 0x0Du, 0x0Fu, 0x0Bu}, {2u, 2u, 1u, 2u, 2u, 2u, 1u, 2u}}},
    /* 11: 0110 0111 0101 1101 1001 1011 1010 1110 */
    {"rs_run_diagonal_21", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x06u, 0x0Eu, 0x0Au, 0x0Bu, 0x09u, 0x0Du, 0x05u, 0x07u}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 12: 0101 0111 0110 1110 1010 1011 1001 1101 */
    {"rs_run_lateral_21", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x0Au, 0x0Eu, 0x06u, 0x07u, 0x05u, 0x0Du, 0x09u, 0x0Bu}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 13: 0010 0000 0100 0101 0001 0000 1000 1010 */
    {"rs_walk_diagonal_432_lateral_pairs", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x04u, 0x00u, 0x02u, 0x0Au, 0x08u, 0x00u, 0x01u, 0x05u}, {2u, 1u, 2u, 2u, 2u, 1u, 2u, 2u}}},
    /* 14: 0010 0110 0100 0101 0001 1001 1000 1010 */
    {"rs_walk_diagonal_32", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x04u, 0x06u, 0x02u, 0x0Au, 0x08u, 0x09u, 0x01u, 0x05u}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 15: 0000 0010 0110 0100 0000 0001 1001 1000 */
    {"rs_walk_diagonal_432_diagonal_pairs", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x00u, 0x04u, 0x06u, 0x02u, 0x00u, 0x08u, 0x09u, 0x01u}, {2u, 1u, 1u, 1u, 2u, 1u, 1u, 1u}}},
    /* 16: 0001 0000 0100 0110 0010 0000 1000 1001 */
    {"rs_walk_lateral_432_diagonal_pairs", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x08u, 0x00u, 0x02u, 0x06u, 0x04u, 0x00u, 0x01u, 0x09u}, {1u, 2u, 1u, 1u, 1u, 2u, 1u, 1u}}},
    /* 17: 0001 0101 0100 0110 0010 1010 1000 1001 */
    {"rs_walk_lateral_32", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x08u, 0x0Au, 0x02u, 0x06u, 0x04u, 0x05u, 0x01u, 0x09u}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 18: 0000 0001 0101 0100 0000 0010 1010 1000 */
    {"rs_walk_lateral_432_lateral_pairs", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x00u, 0x08u, 0x0Au, 0x02u, 0x00u, 0x04u, 0x05u, 0x01u}, {1u, 2u, 2u, 2u, 1u, 2u, 2u, 2u}}},
    /* 19: 0000 0010 0000 0100 0000 0001 0000 1000 */
    {"rs_walk_diagonal_43", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x00u, 0x04u, 0x00u, 0x02u, 0x00u, 0x08u, 0x00u, 0x01u}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 20: 0000 0001 0000 0100 0000 0010 0000 1000 */
    {"rs_walk_lateral_43", SOURCE("Hildebrand 1965/1966 [3, 4] via McGhee 1968 (16 regular symmetric connected quadruped gaits); computed by locomata.theory.hildebrand"),
     {4u, 8u, {0x00u, 0x08u, 0x00u, 0x02u, 0x00u, 0x04u, 0x00u, 0x01u}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 21: 000000 000001 000000 000100 000000 010000 000000 000010 000000 001000 000000 100000 */
    {"hexapod_wave", SOURCE("Wilson 1966, Insect walking (Annu. Rev. Entomol. 11, 103-122): a gait of his model of insect walking (on each side a back-to-front wave of transfers, the two legs of a segment half a cycle apart), a slow one: one leg in transfer at a time; canonical {G, t} computed from the gait formula by Theorem 3 of McGhee 1968 with the smallest whole tau"),
     {6u, 12u, {0x00u, 0x20u, 0x00u, 0x08u, 0x00u, 0x02u, 0x00u, 0x10u, 0x00u, 0x04u, 0x00u, 0x01u}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 22: 000001 000100 010000 000010 001000 100000 */
    {"hexapod_wave_singular", SOURCE("Bessonov & Umnov 1973, The analysis of gaits in six-legged vehicles according to their static stability (Proc. Symp. on Theory and Practice of Robots and Manipulators, Udine): wave gaits are the optimally stable periodic hexapod gaits; this is the wave gait of beta = 5/6 (each leg lands as the one in front of it lifts: phi_L2 = beta, phi_L3 = 2 beta mod 1), as in Song & Waldron 1987 (Int. J. Robotics Research 6(2)); also Wilson 1966, Insect walking (Annu. Rev. Entomol. 11, 103-122): a gait of his model of insect walking (on each side a back-to-front wave of transfers, the two legs of a segment half a cycle apart); canonical {G, t} computed from the gait formula by Theorem 3 of McGhee 1968 with the smallest whole tau"),
     {6u, 6u, {0x20u, 0x08u, 0x02u, 0x10u, 0x04u, 0x01u}, {1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 23: 000100 000110 000010 010010 010000 011000 001000 001001 000001 100001 100000 100100 */
    {"hexapod_ripple", SOURCE("Wilson 1966, Insect walking (Annu. Rev. Entomol. 11, 103-122): a gait of his model of insect walking (on each side a back-to-front wave of transfers, the two legs of a segment half a cycle apart); 'ripple' is the hexapod-robot literature's name for this pattern; canonical {G, t} computed from the gait formula by Theorem 3 of McGhee 1968 with the smallest whole tau"),
     {6u, 12u, {0x08u, 0x18u, 0x10u, 0x12u, 0x02u, 0x06u, 0x04u, 0x24u, 0x20u, 0x21u, 0x01u, 0x09u}, {1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u, 1u}}},
    /* 24: 000110 011000 100001 */
    {"hexapod_tetrapod", SOURCE("McGhee 1968 definitions (Theorem 3: formula -> canonical {G, t}, smallest whole tau); the tetrapod pattern of hexapod robots, legs raised in pairs with four feet always down, close to the tetrapod-like coordination of slowly walking insects (e.g. Drosophila: Szczecinski et al. 2018, J. Exp. Biol. 221, jeb189142). Not a gait of Wilson's 1966 model: the legs of a segment are a third of a cycle apart, not half"),
     {6u, 3u, {0x18u, 0x06u, 0x21u}, {1u, 1u, 1u}}},
    /* 25: 011001 100110 */
    {"hexapod_tripod", SOURCE("Wilson 1966, Insect walking (Annu. Rev. Entomol. 11, 103-122): a gait of his model of insect walking (on each side a back-to-front wave of transfers, the two legs of a segment half a cycle apart), its fastest: the alternating tripod of fast-walking insects; canonical {G, t} computed from the gait formula by Theorem 3 of McGhee 1968 with the smallest whole tau"),
     {6u, 2u, {0x26u, 0x19u}, {1u, 1u}}},
};

uint8_t lm_gait_catalog_count(void)
{
    return (uint8_t)(sizeof catalog / sizeof catalog[0]);
}

const lm_gait_catalog_entry *lm_gait_catalog_get(uint8_t id)
{
    return id < lm_gait_catalog_count() ? &catalog[id] : NULL;
}

/* Not strcmp: the firmware links without a C library (docs/firmware.md). */
static bool same_name(const char *a, const char *b)
{
    while (*a != '\0' && *a == *b) {
        a++;
        b++;
    }
    return *a == *b;
}

int lm_gait_catalog_find(const char *name)
{
    if (name == NULL) {
        return -1;
    }
    for (uint8_t id = 0; id < lm_gait_catalog_count(); id++) {
        if (same_name(catalog[id].name, name)) {
            return id;
        }
    }
    return -1;
}
