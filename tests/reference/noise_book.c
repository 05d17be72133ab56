/*
 * The book's noise and turbulence (Appendix B.6.1, B.6.2; Peachey's value
 * noise), as the listing gives them, with the fixes of shared/ERRATA.md.
 * A test-only reference: the core's kernel is checked against it (values)
 * and timed beside it (scripts/bench.py); nothing of it ships.
 *
 * Kept from the listing: the permutation table, PERM/INDEX hashing, the
 * 4 x 4 x 4 lattice loop that splines x, then y, then z, and the FP
 * coefficient matrix of the four-point spline.
 *
 * Changed, each after ERRATA.md:
 *   - FLOOR truncated toward zero ((int)(x)); it is floor, so the field is
 *     continuous at negative integers.
 *   - valueTableInit drew from C's rand(), which differs between
 *     platforms; the table is handed in (the core's B.6.3 generator makes
 *     it), so both sides use the same lattice values.
 *   - The typos `RANDNBR ww`, `TABSIZEx` and `[i+1] = lattice(...)` (for
 *     `xknots[i+1]`) are gone.
 *   - MINFREQ and MAXFREQ were undefined; they are turbulence's arguments.
 *   - float becomes double: the comparison is to 1e-12.
 *
 * Build: gcc -O2 -shared -fPIC -fno-semantic-interposition noise_book.c -o noise_book.so -lm
 * (tests/_noise_book_oracle.py does, once per process).
 */

#include <math.h>

#define TABSIZE          256
#define TABMASK          (TABSIZE - 1)
#define PERM(x)          perm[(x) & TABMASK]
#define INDEX(ix, iy, iz) PERM((ix) + PERM((iy) + PERM(iz)))
#define FLOOR(x)         ((int)floor(x))

/* The listing's permutation table; set_permutation replaces it. */
static unsigned char perm[TABSIZE] = {
    225, 155, 210, 108, 175, 199, 221, 144, 203, 116, 70, 213, 69, 158, 33, 252,
    5, 82, 173, 133, 222, 139, 174, 27, 9, 71, 90, 246, 75, 130, 91, 191,
    169, 138, 2, 151, 194, 235, 81, 7, 25, 113, 228, 159, 205, 253, 134, 142,
    248, 65, 224, 217, 22, 121, 229, 63, 89, 103, 96, 104, 156, 17, 201, 129,
    36, 8, 165, 110, 237, 117, 231, 56, 132, 211, 152, 20, 181, 111, 239, 218,
    170, 163, 51, 172, 157, 47, 80, 212, 176, 250, 87, 49, 99, 242, 136, 189,
    162, 115, 44, 43, 124, 94, 150, 16, 141, 247, 32, 10, 198, 223, 255, 72,
    53, 131, 84, 57, 220, 197, 58, 50, 208, 11, 241, 28, 3, 192, 62, 202,
    18, 215, 153, 24, 76, 41, 15, 179, 39, 46, 55, 6, 128, 167, 23, 188,
    106, 34, 187, 140, 164, 73, 112, 182, 244, 195, 227, 13, 35, 77, 196, 185,
    26, 200, 226, 119, 31, 123, 168, 125, 249, 68, 183, 230, 177, 135, 160, 180,
    12, 1, 243, 148, 102, 166, 38, 238, 251, 37, 240, 126, 64, 74, 161, 40,
    184, 149, 171, 178, 101, 66, 29, 59, 146, 61, 254, 107, 42, 86, 154, 4,
    236, 232, 120, 21, 233, 209, 45, 98, 193, 114, 78, 19, 206, 14, 118, 127,
    48, 79, 147, 85, 30, 207, 219, 54, 88, 234, 190, 122, 95, 67, 143, 109,
    137, 214, 145, 93, 92, 100, 245, 0, 216, 186, 60, 83, 105, 97, 204, 52,
};

static double valueTab[TABSIZE];

/* VALUE TABLE INIT: the listing's srand/rand loop replaced by given values. */
void valueTableInit(const double *values)
{
    int i;
    for (i = 0; i < TABSIZE; i++)
        valueTab[i] = values[i];
}

void set_permutation(const unsigned char *table)
{
    int i;
    for (i = 0; i < TABSIZE; i++)
        perm[i] = table[i];
}

/* LATTICE: the value at an integer lattice point. */
double lattice(int ix, int iy, int iz)
{
    return valueTab[INDEX(ix, iy, iz)];
}

#define FP00 -0.5
#define FP01 1.5
#define FP02 -1.5
#define FP03 0.5
#define FP10 1.0
#define FP11 -2.5
#define FP12 2.0
#define FP13 -0.5
#define FP20 -0.5
#define FP21 0.0
#define FP22 0.5
#define FP23 0.0
#define FP30 0.0
#define FP31 1.0
#define FP32 0.0
#define FP33 0.0

/* The four-point (Catmull-Rom) spline between knots[1] and knots[2]. */
double spline(double u, const double *knots)
{
    double c3, c2, c1, c0;
    c3 = FP00 * knots[0] + FP01 * knots[1] + FP02 * knots[2] + FP03 * knots[3];
    c2 = FP10 * knots[0] + FP11 * knots[1] + FP12 * knots[2] + FP13 * knots[3];
    c1 = FP20 * knots[0] + FP21 * knots[1] + FP22 * knots[2] + FP23 * knots[3];
    c0 = FP30 * knots[0] + FP31 * knots[1] + FP32 * knots[2] + FP33 * knots[3];
    return ((c3 * u + c2) * u + c1) * u + c0;
}

/* NOISE (B.6.1). */
double noise(double x, double y, double z)
{
    int ix, iy, iz;
    int i, j, k;
    double fx, fy, fz;
    double xknots[4], yknots[4], zknots[4];

    ix = FLOOR(x);
    fx = x - ix;
    iy = FLOOR(y);
    fy = y - iy;
    iz = FLOOR(z);
    fz = z - iz;
    for (k = -1; k <= 2; k++) {
        for (j = -1; j <= 2; j++) {
            for (i = -1; i <= 2; i++)
                xknots[i + 1] = lattice(ix + i, iy + j, iz + k);
            yknots[j + 1] = spline(fx, xknots);
        }
        zknots[k + 1] = spline(fy, yknots);
    }
    return spline(fz, zknots);
}

/* TURBULENCE (B.6.2), with MINFREQ and MAXFREQ as arguments. */
double turbulence(double x, double y, double z, double minfreq, double maxfreq)
{
    double f;
    double value = 0;
    for (f = minfreq; f < maxfreq; f *= 2)
        value += fabs(noise(x * f, y * f, z * f)) / f;
    return value;
}

/* Loops over n points (x, y, z interleaved) for the Python side; one thread. */
void noise_points(const double *points, long n, double *out)
{
    long p;
    for (p = 0; p < n; p++)
        out[p] = noise(points[3 * p], points[3 * p + 1], points[3 * p + 2]);
}

void turbulence_points(const double *points, long n, double minfreq, double maxfreq, double *out)
{
    long p;
    for (p = 0; p < n; p++)
        out[p] = turbulence(points[3 * p], points[3 * p + 1], points[3 * p + 2], minfreq, maxfreq);
}
