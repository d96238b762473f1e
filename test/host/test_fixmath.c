/* Host tests of src/math/fixmath.c against libm. */
#include <math.h>
#include <stdlib.h>

#include "fixmath.h"
#include "testlib.h"

static const double PI = 3.14159265358979323846;

TEST(test_fixmath_wrap)
{
	CHECK_EQ(fx_wrap_cdeg(0), 0);
	CHECK_EQ(fx_wrap_cdeg(18000), 18000);
	CHECK_EQ(fx_wrap_cdeg(-18000), 18000);
	CHECK_EQ(fx_wrap_cdeg(18001), -17999);
	CHECK_EQ(fx_wrap_cdeg(36000), 0);
	CHECK_EQ(fx_wrap_cdeg(-36100), -100);
	CHECK_EQ(fx_wrap_cdeg(INT32_MAX), fx_wrap_cdeg(INT32_MAX % 36000));
	CHECK_EQ(fx_wrap_cdeg(INT32_MIN), fx_wrap_cdeg(INT32_MIN % 36000));
	for (int32_t a = -100000; a <= 100000; a += 7) {
		int16_t w = fx_wrap_cdeg(a);
		CHECK(w > -18000 && w <= 18000);
		CHECK((a - w) % 36000 == 0);
	}
}

TEST(test_fixmath_sin_cos_accuracy)
{
	int worst = 0;
	for (int32_t a = -72000; a <= 72000; a++) {
		double r = a / 100.0 * PI / 180.0;
		int es = abs(fx_sin_q15(a) - (int)lround(fmin(32767, sin(r) * 32768)));
		int ec = abs(fx_cos_q15(a) - (int)lround(fmin(32767, cos(r) * 32768)));
		worst = es > worst ? es : worst;
		worst = ec > worst ? ec : worst;
	}
	printf("  sin/cos worst error %d Q15 steps\n", worst);
	CHECK(worst <= 2);
	CHECK_EQ(fx_sin_q15(9000), 32767);
	CHECK_EQ(fx_sin_q15(-9000), -32767);
	CHECK_EQ(fx_cos_q15(18000), -32767);
	CHECK_EQ(fx_sin_q15(0), 0);
}

TEST(test_fixmath_atan2_accuracy)
{
	double worst = 0;
	for (int y = -300; y <= 300; y += 3)
		for (int x = -300; x <= 300; x += 3) {
			if (!x && !y)
				continue;
			double want = atan2(y, x) * 180.0 / PI * 100.0;
			double got = fx_atan2_cdeg(y, x);
			double err = fabs(got - want);
			if (err > 18000)
				err = 36000 - err; /* ±180° are the same angle */
			worst = err > worst ? err : worst;
		}
	/* Large and lopsided vectors. */
	static const int32_t big[][2] = { { 1000000000, 1 },         { 1, -1000000000 },
		                              { -700000000, 699999999 }, { 123456789, -987654321 },
		                              { INT32_MAX, INT32_MAX },  { -INT32_MAX, 3 } };
	for (size_t i = 0; i < sizeof big / sizeof big[0]; i++) {
		double want = atan2((double)big[i][0], (double)big[i][1]) * 18000.0 / PI;
		double err = fabs(fx_atan2_cdeg(big[i][0], big[i][1]) - want);
		if (err > 18000)
			err = 36000 - err;
		worst = err > worst ? err : worst;
	}
	printf("  atan2 worst error %.2f cdeg\n", worst);
	CHECK(worst <= 2.0);
	CHECK_EQ(fx_atan2_cdeg(0, 0), 0);
	CHECK_EQ(fx_atan2_cdeg(0, -5), 18000);
	CHECK_EQ(fx_atan2_cdeg(5, 0), 9000);
	CHECK_EQ(fx_atan2_cdeg(-5, 0), -9000);
}

TEST(test_fixmath_sqrt_hypot)
{
	for (uint32_t v = 0; v < 200000; v++) {
		uint32_t r = fx_isqrt32(v);
		if (!(r * r <= v && (r + 1) * (r + 1) > v)) {
			CHECK_MSG(0, "isqrt(%u) = %u", v, r);
			break;
		}
	}
	CHECK_EQ(fx_isqrt32(UINT32_MAX), 65535);
	CHECK_EQ(fx_isqrt32(4294836225u), 65535);
	CHECK_EQ(fx_isqrt32(4294836224u), 65534);
	CHECK_EQ(fx_hypot(3, 4), 5);
	CHECK_EQ(fx_hypot(-3, -4), 5);
	CHECK_EQ(fx_hypot(0, 0), 0);
	double worst_rel = 0;
	static const int32_t v[][2] = {
		{ 100000, 100000 }, { 1 << 29, 3 }, { -(1 << 29), 1 << 29 }, { 40000, -30000 }
	};
	for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
		double want = hypot(v[i][0], v[i][1]);
		double rel = fabs(fx_hypot(v[i][0], v[i][1]) - want) / want;
		worst_rel = rel > worst_rel ? rel : worst_rel;
	}
	CHECK(worst_rel < 1e-4);
	CHECK_EQ(fx_mul_q15(1000, 16384), 500);
	CHECK_EQ(fx_mul_q15(-1000, 16384), -500);
	for (int32_t x = -3000000; x <= 3000000; x += 997)
		for (int q = -32767; q <= 32767; q += 4093)
			CHECK_EQ(fx_mul_q15(x, (int16_t)q), (int32_t)floor((double)x * q / 32768.0));
}
