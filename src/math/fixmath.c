/* fixmath.c: see fixmath.h. Tables live in flash on the AVR. */
#include "fixmath.h"

#include "compiler.h"

/* sin(i°) for i = 0..90, Q15 (sin 90° saturated to 32767). */
static const FLASH uint16_t sin_deg_q15[91] = {
	0,     572,   1144,  1715,  2286,  2856,  3425,  3993,  4560,  5126,  5690,  6252,  6813,
	7371,  7927,  8481,  9032,  9580,  10126, 10668, 11207, 11743, 12275, 12803, 13328, 13848,
	14365, 14876, 15384, 15886, 16384, 16877, 17364, 17847, 18324, 18795, 19261, 19720, 20174,
	20622, 21063, 21498, 21926, 22348, 22763, 23170, 23571, 23965, 24351, 24730, 25102, 25466,
	25822, 26170, 26510, 26842, 27166, 27482, 27789, 28088, 28378, 28660, 28932, 29197, 29452,
	29698, 29935, 30163, 30382, 30592, 30792, 30983, 31164, 31336, 31499, 31651, 31795, 31928,
	32052, 32166, 32270, 32365, 32449, 32524, 32588, 32643, 32688, 32723, 32748, 32763, 32767,
};

/* atan(i/64) for i = 0..64, in cdeg. */
static const FLASH uint16_t atan_cdeg[65] = {
	0,    90,   179,  268,  358,  447,  536,  624,  713,  800,  888,  975,  1062,
	1148, 1234, 1319, 1404, 1488, 1571, 1653, 1735, 1817, 1897, 1977, 2056, 2134,
	2211, 2287, 2363, 2438, 2511, 2584, 2657, 2728, 2798, 2867, 2936, 3003, 3070,
	3136, 3201, 3264, 3327, 3390, 3451, 3511, 3571, 3629, 3687, 3744, 3800, 3855,
	3909, 3963, 4016, 4067, 4119, 4169, 4218, 4267, 4315, 4363, 4409, 4455, 4500,
};

int16_t fx_wrap_cdeg(int32_t cdeg)
{
	if (cdeg <= -36000 || cdeg >= 36000)
		cdeg %= 36000; /* a 32-bit division (~600 cycles on the AVR): only when needed */
	/* now in (-36000, 36000) */
	if (cdeg > 18000)
		cdeg -= 36000;
	else if (cdeg <= -18000)
		cdeg += 36000;
	return (int16_t)cdeg;
}

/* sin over the first quadrant, 0..9000 cdeg, by linear interpolation between whole degrees.
 * The divisions by 100 are multiplies by reciprocals, exact over their ranges (checked
 * exhaustively): cdeg / 100 = cdeg x 5243 >> 19 for cdeg <= 18001, and x / 100 =
 * (x / 4) x 5243 >> 17 for x < 56800 (floor(floor(x / 4) / 25) = floor(x / 100)). A 16-bit
 * division is a ~200-cycle library loop on the AVR; a 16 x 16 multiply is a few cycles. */
static int16_t sin_quadrant(uint16_t cdeg)
{
	/* (p >> 16) >> 3, not p >> 19: shifts by whole bytes are register moves on the AVR, a
	 * 32-bit shift by 19 is a 19-pass loop. */
	uint8_t i = (uint8_t)((uint16_t)(((uint32_t)cdeg * 5243u) >> 16) >> 3);
	uint8_t frac = (uint8_t)(cdeg - (uint16_t)i * 100u);
	uint16_t lo = sin_deg_q15[i];
	if (frac == 0)
		return (int16_t)lo;
	uint16_t step = (uint16_t)(sin_deg_q15[i + 1] - lo); /* <= 572 */
	/* step <= 572 and frac <= 99: step x frac + 50 <= 56678, within the reciprocal's range. */
	uint16_t x = (uint16_t)(step * frac + 50u);
	return (int16_t)(lo + ((uint16_t)(((uint32_t)(x >> 2) * 5243u) >> 16) >> 1));
}

int16_t fx_sin_q15(int32_t cdeg)
{
	int16_t a = fx_wrap_cdeg(cdeg); /* (-18000, 18000] */
	uint8_t negative = a < 0;
	uint16_t m = (uint16_t)(negative ? -a : a); /* 0..18000 */
	if (m > 9000)
		m = (uint16_t)(18000 - m); /* sin(180° - x) = sin x */
	int16_t s = sin_quadrant(m);
	return negative ? (int16_t)-s : s;
}

int16_t fx_cos_q15(int32_t cdeg)
{
	return fx_sin_q15(cdeg + 9000);
}

int16_t fx_atan2_cdeg(int32_t y, int32_t x)
{
	if (x == 0 && y == 0)
		return 0;
	uint32_t ax = x < 0 ? 0u - (uint32_t)x : (uint32_t)x; /* exact even for INT32_MIN */
	uint32_t ay = y < 0 ? 0u - (uint32_t)y : (uint32_t)y;
	uint8_t swap = ay > ax;
	uint32_t hi = swap ? ay : ax, lo = swap ? ax : ay;
	while (hi >= 0x10000u) { /* keep lo << 16 within 32 bits */
		hi >>= 1;
		lo >>= 1;
	}
	/* r = lo / hi in [0, 1] as a fraction of 64 table steps, with 10 more bits. */
	uint32_t r = (hi == 0) ? 0 : (lo << 16) / hi; /* Q16 */
	uint8_t i = (uint8_t)(r >> 10);               /* table index 0..64 */
	uint16_t frac = (uint16_t)(r & 0x3FF);        /* Q10 between entries */
	uint16_t a = atan_cdeg[i];
	if (i < 64)
		a = (uint16_t)(a + (((uint32_t)(atan_cdeg[i + 1] - a) * frac + 512) >> 10));
	int32_t ang = swap ? 9000 - a : a; /* first octant -> quadrant */
	if (x < 0)
		ang = 18000 - ang;
	if (y < 0)
		ang = -ang;
	return fx_wrap_cdeg(ang);
}

uint16_t fx_isqrt32(uint32_t v)
{
	uint32_t root = 0, bit = 1ul << 30;
	while (bit > v)
		bit >>= 2;
	while (bit) {
		if (v >= root + bit) {
			v -= root + bit;
			root = (root >> 1) + bit;
		} else {
			root >>= 1;
		}
		bit >>= 2;
	}
	return (uint16_t)root;
}

uint32_t fx_hypot(int32_t dx, int32_t dy)
{
	uint32_t ax = dx < 0 ? 0u - (uint32_t)dx : (uint32_t)dx;
	uint32_t ay = dy < 0 ? 0u - (uint32_t)dy : (uint32_t)dy;
	uint8_t shift = 0;
	while ((ax | ay) >= 0x8000u) { /* squares must sum below 2^31 */
		ax >>= 1;
		ay >>= 1;
		shift++;
	}
	return (uint32_t)fx_isqrt32(ax * ax + ay * ay) << shift;
}

int32_t fx_mul_q15(int32_t v, int16_t q15)
{
	/* v = hi·2^16 + lo with 0 <= lo < 2^16: v·q >> 15 = 2·hi·q + (lo·q >> 15), exactly, and
	 * x >> 15 = 2·(x >> 16) + bit 15 of x (floor division by 2^15 in two's complement). Two
	 * 16 x 16 multiplies and whole-byte shifts: no 64-bit product, no 32 x 32 multiply and
	 * no 15-pass shift loop on the AVR. */
	int32_t x = fx_mul16su(q15, (uint16_t)v);                           /* |x| < 2^31 */
	int32_t r = fx_mul16((int16_t)(v >> 16), q15) + (int16_t)(x >> 16); /* <= 2^30 + 2^15 */
	return r * 2 + (((uint16_t)x >> 15) & 1u);
}
