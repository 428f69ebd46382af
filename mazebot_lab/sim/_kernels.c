/* The simulator's inner loops in C: one call per sensor reading or per control period
 * (and the two other costs of every tick: the log's JSON messages, json_object, and the
 * link's telemetry checks, ints_within).
 *
 * Each function does exactly what its numpy (or plain Python) counterpart does, in the
 * same order of operations, so a reading differs from the reference by rounding only
 * (tests/test_kernels.py holds them side by side):
 *
 *   Optics.current    ReflectanceArray.reference_current (reflectance.py): the beams' rays
 *                     and the posts' glint against the maze's Boxes (rays.py's slab trace;
 *                     Boxes.trace, one ray, for the tests)
 *   digitise          ReflectanceArray.reference_digitise: noise, 4 us timer and timeout
 *   magnetometer_reading  Magnetometer.read as Magnetometer.field_uT: the dipoles near the
 *                     sensor, Earth, axes, noise (dipole_field_uT, their sum alone, for the
 *                     tests)
 *   drive             RobotBody.drive's physics steps, through Chipmunk's own functions
 *                     (pymunk's, by address), so no Python runs between two steps
 *   poll_encoder      Simulator's encoder polling over one control period, one wheel
 *   Period.run        Simulator._run_period_reference: a whole control period's motors,
 *                     physics steps and encoder polls, pulse limits one step at a time
 *   Period.step_frame Simulator._step_python under the usual reading (emitters on, steady
 *                     light), from the state the Period holds (the Simulator's, read and
 *                     set as its attributes): the period, then the reflective sensors and
 *                     the magnetometer, its random numbers drawn here from the run's numpy
 *                     bit generator in the order the Python step draws them, the camera
 *                     frame's timing, the SensorFrame and the Pose, in one call
 *   json_object       logs/recorder.py's _JSON.encode of one message
 *   log_json          a tick's messages, each encoded so and handed to its channel
 *   frame_transform   logs/scene.py's frame_transform(...).encode(): /tf's protobuf
 *   pose_in_frame     logs/scene.py's pose_in_frame(...).encode(): the camera's pose
 *   line_strip_scene  logs/scene.py's trail_scene(...).encode(): the trail
 *   cobs_encode, cobs_decode, link_frame  link/codec.py's COBS and a frame's bytes (the
 *                     CRC-16 binascii.crc_hqx computes)
 *   ints_within       link/messages.py Telemetry's range checks, when they all pass
 *   new_frozen        a frozen dataclass's __init__ given every field (robot/frames.py's
 *                     SensorFrame, made once a control period)
 *
 * No randomness of its own: the caller draws every random number, in its fixed order, or
 * (step_frame) the same numbers are drawn here from the caller's numpy bit generator with
 * numpy's own functions.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>

#include <math.h>
#include <stdint.h>
#include <string.h>

/* numpy's distributions over its bit generators (libnpyrandom, shipped with numpy for
 * extensions): Generator.standard_normal and Generator.random, number for number */
#include <numpy/random/distributions.h>

#define NO_MATERIAL 0
#define POST_MATERIAL 2 /* sim/world.py POST */
#define TINY 1e-12
#define MAX_RAYS 64     /* rays across one beam */

static PyTypeObject BoxesType;

static inline double dmin(double a, double b) { return b < a ? b : a; }
static inline double dmax(double a, double b) { return b > a ? b : a; }

/* A buffer of float64 values (numpy's "d"). */
static int is_float64(const Py_buffer *view) {
    return view->itemsize == 8 && view->format && strcmp(view->format, "d") == 0;
}

/* ---------------------------------------------------------------- boxes and their blocks */

typedef struct {
    int cx, cy, reach; /* the block: cells within reach of (cx, cy); reach 0 = not built */
    double x0, y0, x1, y1;
    Py_ssize_t n;
    Py_ssize_t *index; /* the boxes touching it, in the maze's order */
    /* the same boxes' sides, side by side (lo_x[k] is the box index[k]'s), and room for a
     * ray's entering and leaving distances to each: slab's two passes */
    double *lo_x, *lo_y, *hi_x, *hi_y, *t, *tx_in, *ty_in;
} Block;

typedef struct {
    PyObject_HEAD
    Py_ssize_t n;
    double *lo_x, *lo_y, *hi_x, *hi_y;
    long *material;
    double cell_m;
    Block near, wide;
} BoxesObject;

static void block_free(Block *b) {
    PyMem_Free(b->index);
    PyMem_Free(b->lo_x);
    b->index = NULL;
    b->lo_x = NULL;
}

/* Room for a block of up to count boxes; 0, or -1 when out of memory. */
static int block_alloc(Block *b, size_t count) {
    b->index = PyMem_Calloc(count, sizeof(Py_ssize_t));
    b->lo_x = PyMem_Calloc(7 * count, sizeof(double));
    if (!b->index || !b->lo_x) return -1;
    b->lo_y = b->lo_x + count;
    b->hi_x = b->lo_x + 2 * count;
    b->hi_y = b->lo_x + 3 * count;
    b->t = b->lo_x + 4 * count;
    b->tx_in = b->lo_x + 5 * count;
    b->ty_in = b->lo_x + 6 * count;
    return 0;
}

static void Boxes_dealloc(BoxesObject *self) {
    PyMem_Free(self->lo_x);
    PyMem_Free(self->material);
    block_free(&self->near);
    block_free(&self->wide);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

/* A 1-d buffer of n items of the given format ("d" double, "q"/"l" 64-bit int). */
static int read_buffer(PyObject *obj, const char *name, char kind, Py_ssize_t n, void *out) {
    Py_buffer view;
    if (PyObject_GetBuffer(obj, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return -1;
    int ok = view.ndim == 1 && view.shape[0] == n && view.itemsize == 8 && view.format &&
             (kind == 'd' ? is_float64(&view)
                          : (strcmp(view.format, "q") == 0 || strcmp(view.format, "l") == 0));
    if (ok) memcpy(out, view.buf, (size_t)n * 8);
    PyBuffer_Release(&view);
    if (!ok) {
        PyErr_Format(PyExc_ValueError, "%s must be %zd %s", name, n,
                     kind == 'd' ? "float64 values" : "int64 values");
        return -1;
    }
    return 0;
}

static Py_ssize_t buffer_length(PyObject *obj) {
    Py_buffer view;
    if (PyObject_GetBuffer(obj, &view, PyBUF_C_CONTIGUOUS) < 0) return -1;
    Py_ssize_t n = view.ndim == 1 ? view.shape[0] : -1;
    PyBuffer_Release(&view);
    if (n < 0) PyErr_SetString(PyExc_ValueError, "box arrays must be 1-d");
    return n;
}

static int Boxes_init(BoxesObject *self, PyObject *args, PyObject *kwds) {
    static char *names[] = {"lo_x", "lo_y", "hi_x", "hi_y", "material", "cell_m", NULL};
    PyObject *lo_x, *lo_y, *hi_x, *hi_y, *material;
    double cell_m;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "OOOOOd", names, &lo_x, &lo_y, &hi_x, &hi_y,
                                     &material, &cell_m))
        return -1;
    Py_ssize_t n = buffer_length(lo_x);
    if (n < 0) return -1;
    if (!(cell_m > 0)) {
        PyErr_SetString(PyExc_ValueError, "cell_m must be positive");
        return -1;
    }
    size_t count = n > 0 ? (size_t)n : 1;
    /* __init__ called again on the same object: the old arrays go */
    PyMem_Free(self->lo_x);
    PyMem_Free(self->material);
    block_free(&self->near);
    block_free(&self->wide);
    self->near.reach = self->wide.reach = 0;
    self->lo_x = PyMem_Calloc(4 * count, sizeof(double));
    self->material = PyMem_Calloc(count, sizeof(long));
    if (!self->lo_x || !self->material || block_alloc(&self->near, count) < 0 ||
        block_alloc(&self->wide, count) < 0) {
        PyErr_NoMemory();
        return -1;
    }
    self->lo_y = self->lo_x + count;
    self->hi_x = self->lo_x + 2 * count;
    self->hi_y = self->lo_x + 3 * count;
    self->n = n;
    self->cell_m = cell_m;
    if (read_buffer(lo_x, "lo_x", 'd', n, self->lo_x) < 0 ||
        read_buffer(lo_y, "lo_y", 'd', n, self->lo_y) < 0 ||
        read_buffer(hi_x, "hi_x", 'd', n, self->hi_x) < 0 ||
        read_buffer(hi_y, "hi_y", 'd', n, self->hi_y) < 0 ||
        read_buffer(material, "material", 'q', n, self->material) < 0)
        return -1;
    return 0;
}

/* rays.MazeBoxes._block: the boxes touching the cells within reach of the one holding
 * (x, y), kept until a query falls in another cell. */
static Block *block_at(BoxesObject *self, Block *b, double x, double y, int reach) {
    int cx = (int)floor(x / self->cell_m), cy = (int)floor(y / self->cell_m);
    if (b->reach == reach && b->cx == cx && b->cy == cy) return b;
    double cell = self->cell_m;
    b->cx = cx;
    b->cy = cy;
    b->reach = reach;
    b->x0 = (cx - reach) * cell;
    b->y0 = (cy - reach) * cell;
    b->x1 = (cx + 1 + reach) * cell;
    b->y1 = (cy + 1 + reach) * cell;
    Py_ssize_t k = 0;
    for (Py_ssize_t i = 0; i < self->n; i++) {
        if (self->hi_x[i] >= b->x0 && self->lo_x[i] <= b->x1 && self->hi_y[i] >= b->y0 &&
            self->lo_y[i] <= b->y1) {
            b->index[k] = i;
            b->lo_x[k] = self->lo_x[i];
            b->lo_y[k] = self->lo_y[i];
            b->hi_x[k] = self->hi_x[i];
            b->hi_y[k] = self->hi_y[i];
            k++;
        }
    }
    b->n = k;
    return b;
}

typedef struct {
    double distance_m, cos_incidence;
    long material;
} Hit;

/* Each box's entering and leaving distances along a ray from (px, py), 1/dx and 1/dy given:
 * t the distance it enters at (inf: it misses), tx_in and ty_in where it crosses each
 * axis's slab. The same operations on every box (a loop the compiler runs on several boxes
 * at once, each as it would alone). */
static void slab_distances(Py_ssize_t n, const double *restrict lo_x,
                           const double *restrict lo_y, const double *restrict hi_x,
                           const double *restrict hi_y, double px, double py, double inv_x,
                           double inv_y, double *restrict ts, double *restrict txs,
                           double *restrict tys) {
    for (Py_ssize_t k = 0; k < n; k++) {
        double tx1 = (lo_x[k] - px) * inv_x;
        double tx2 = (hi_x[k] - px) * inv_x;
        double ty1 = (lo_y[k] - py) * inv_y;
        double ty2 = (hi_y[k] - py) * inv_y;
        double tx_in = dmin(tx1, tx2), ty_in = dmin(ty1, ty2);
        double t_out = dmin(dmax(tx1, tx2), dmax(ty1, ty2));
        double t = dmax(dmax(tx_in, ty_in), 0.0);
        ts[k] = t_out < t ? INFINITY : t;
        txs[k] = tx_in;
        tys[k] = ty_in;
    }
}

/* rays._Nearby.slab for one ray: the first box it meets (inf: none). dx, dy already kept
 * away from 0. Every box's distances, then the first of the nearest, as argmin. */
static Hit slab(const BoxesObject *boxes, const Block *b, double px, double py, double dx,
                double dy) {
    Hit hit = {INFINITY, 0.0, NO_MATERIAL};
    Py_ssize_t n = b->n;
    if (n == 0) return hit;
    slab_distances(n, b->lo_x, b->lo_y, b->hi_x, b->hi_y, px, py, 1.0 / dx, 1.0 / dy, b->t,
                   b->tx_in, b->ty_in);
    const double *ts = b->t;
    Py_ssize_t best = 0;
    double best_t = ts[0];
    for (Py_ssize_t k = 1; k < n; k++) {
        if (ts[k] < best_t) { /* the first of equals, as argmin */
            best = k;
            best_t = ts[k];
        }
    }
    hit.distance_m = best_t;
    hit.material = boxes->material[b->index[best]];
    /* The face entered last (the larger entering t) is the one the ray met. */
    hit.cos_incidence = b->tx_in[best] >= b->ty_in[best] ? fabs(dx) : fabs(dy);
    return hit;
}

typedef struct {
    double max_range_m;
    int wide_reach;
} TraceSpec;

/* rays.MazeBoxes.trace for one ray of a reading whose first ray started at the origin of
 * the near block: a hit nearer than the block's edge is final, the rest are traced again
 * against the wide block; then nothing beyond range. */
static Hit trace(BoxesObject *boxes, const Block *near, double x0, double y0, double px,
                 double py, double angle, const TraceSpec *spec) {
    double dx = cos(angle), dy = sin(angle);
    if (fabs(dx) < TINY) dx = TINY;
    if (fabs(dy) < TINY) dy = TINY;
    Hit hit = slab(boxes, near, px, py, dx, dy);
    double edge = dmin(dmin(px - near->x0, near->x1 - px), dmin(py - near->y0, near->y1 - py));
    if (hit.distance_m > edge && edge < spec->max_range_m) {
        const Block *wide = block_at(boxes, &boxes->wide, x0, y0, spec->wide_reach);
        hit = slab(boxes, wide, px, py, dx, dy);
    }
    if (!(hit.distance_m <= spec->max_range_m)) {
        hit.distance_m = INFINITY;
        hit.material = NO_MATERIAL;
        hit.cos_incidence = 0.0;
    }
    return hit;
}

/* ---------------------------------------------------------------- the beams */

static double arg(PyObject *const *args, Py_ssize_t i, int *failed) {
    double v = PyFloat_AsDouble(args[i]);
    if (v == -1.0 && PyErr_Occurred()) *failed = 1;
    return v;
}

/* The reflective sensors' optics (ReflectanceArray's constants), for Boxes.current. */
typedef struct {
    double mount_x[4], mount_y[4], mount_angle[4];
    int n_rays;
    double offsets[MAX_RAYS], weights[MAX_RAYS], norm;
    double half_angle, max_range, specular_width, glint_range;
    double intercept, slope, far_slope, linear_max, floor_td; /* floor_td: 0.5 resolution */
    double post_mean, glint_sigma;
    int wide_reach;
} Optics;

static int parse_optics(PyObject *seq, Optics *o) {
    /* A flat tuple of floats, in reflectance.py _optics_params()'s order. */
    PyObject *fast = PySequence_Fast(seq, "optics must be a sequence of numbers");
    if (!fast) return -1;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
    PyObject **items = PySequence_Fast_ITEMS(fast);
    int failed = 0;
    if (n < 1) goto bad;
    int n_rays = (int)arg(items, 0, &failed);
    Py_ssize_t want = 1 + 12 + 2 * (Py_ssize_t)n_rays + 13;
    if (failed || n_rays < 1 || n_rays > MAX_RAYS || n != want) goto bad;
    o->n_rays = n_rays;
    Py_ssize_t k = 1;
    for (int i = 0; i < 4; i++) o->mount_x[i] = arg(items, k++, &failed);
    for (int i = 0; i < 4; i++) o->mount_y[i] = arg(items, k++, &failed);
    for (int i = 0; i < 4; i++) o->mount_angle[i] = arg(items, k++, &failed);
    for (int i = 0; i < n_rays; i++) o->offsets[i] = arg(items, k++, &failed);
    for (int i = 0; i < n_rays; i++) o->weights[i] = arg(items, k++, &failed);
    o->norm = arg(items, k++, &failed);
    o->half_angle = arg(items, k++, &failed);
    o->max_range = arg(items, k++, &failed);
    o->specular_width = arg(items, k++, &failed);
    o->glint_range = arg(items, k++, &failed);
    o->intercept = arg(items, k++, &failed);
    o->slope = arg(items, k++, &failed);
    o->far_slope = arg(items, k++, &failed);
    o->linear_max = arg(items, k++, &failed);
    o->floor_td = arg(items, k++, &failed);
    o->post_mean = arg(items, k++, &failed);
    o->glint_sigma = arg(items, k++, &failed);
    o->wide_reach = (int)arg(items, k++, &failed);
    if (failed) goto bad;
    Py_DECREF(fast);
    return 0;
bad:
    Py_DECREF(fast);
    if (!PyErr_Occurred())
        PyErr_Format(PyExc_ValueError, "optics: %zd numbers is not a valid parameter set", n);
    return -1;
}

typedef struct {
    PyObject_HEAD
    Optics o;
    /* read_on's constants (set_reading): each sensor's gain and steady ambient td,
     * the timer's timeout, read noise and resolution, and the charge time, us */
    int has_reading;
    double gain[4], ambient_td[4], timeout, read_noise, resolution, charge;
} OpticsObject;

static int Optics_init(OpticsObject *self, PyObject *args, PyObject *kwds) {
    PyObject *params;
    static char *names[] = {"params", NULL};
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "O", names, &params)) return -1;
    return parse_optics(params, &self->o);
}

/* reflectance.partition_td_us */
static inline double partition_td_us(const Optics *o, double distance_m) {
    double l_cm = dmax(distance_m, 0.0) * 100.0;
    if (l_cm <= o->linear_max) return o->intercept + o->slope * l_cm;
    return o->intercept + o->slope * o->linear_max + o->far_slope * (l_cm - o->linear_max);
}

/* Optics.current(boxes, x_m, y_m, theta_rad, z0, z1, z2, z3): the emitters' light that comes
 * back to each sensor (1/us, nominal gain) at the robot's pose, z the glint's four standard
 * normal draws. As reflectance.py's reference, ReflectanceArray.reflected_current_reference. */
static void optics_current(const Optics *o, BoxesObject *boxes, double px, double py,
                           double theta, const double z[4], double current[4]);

static PyObject *Optics_current(OpticsObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 8) {
        PyErr_SetString(PyExc_TypeError, "current(boxes, x_m, y_m, theta_rad, z0, z1, z2, z3)");
        return NULL;
    }
    if (!PyObject_TypeCheck(args[0], &BoxesType)) {
        PyErr_SetString(PyExc_TypeError, "current: boxes must be a Boxes");
        return NULL;
    }
    int failed = 0;
    double px = arg(args, 1, &failed), py = arg(args, 2, &failed), theta = arg(args, 3, &failed);
    double z[4];
    for (int i = 0; i < 4; i++) z[i] = arg(args, 4 + i, &failed);
    if (failed) return NULL;
    double current[4];
    optics_current(&self->o, (BoxesObject *)args[0], px, py, theta, z, current);
    return Py_BuildValue("(dddd)", current[0], current[1], current[2], current[3]);
}

static void optics_current(const Optics *o, BoxesObject *boxes, double px, double py,
                           double theta, const double z[4], double current[4]) {
    /* sensor_origins */
    double cos_t = cos(theta), sin_t = sin(theta);
    double sx[4], sy[4], beam[4];
    for (int i = 0; i < 4; i++) {
        sx[i] = px + o->mount_x[i] * cos_t - o->mount_y[i] * sin_t;
        sy[i] = py + o->mount_x[i] * sin_t + o->mount_y[i] * cos_t;
        beam[i] = theta + o->mount_angle[i];
    }
    TraceSpec spec = {o->max_range, o->wide_reach};
    const Block *near = block_at(boxes, &boxes->near, sx[0], sy[0], 1);

    /* The beams' rays: Lambert's cosine over the partitions and the posts' diffuse part. */
    for (int i = 0; i < 4; i++) {
        double sum = 0.0;
        for (int k = 0; k < o->n_rays; k++) {
            Hit hit = trace(boxes, near, sx[0], sy[0], sx[i], sy[i], beam[i] + o->offsets[k],
                            &spec);
            double diffuse = 0.0;
            if (hit.material != NO_MATERIAL) {
                double td = dmax(partition_td_us(o, hit.distance_m), o->floor_td);
                diffuse = hit.cos_incidence / td;
            }
            sum += diffuse * o->weights[k];
        }
        current[i] = sum / o->norm;
    }

    /* The posts' glint (ReflectanceArray._glint): per sensor and face pair near the first
     * sensor, specular lobe x beam profile x 1/l^3 fade, unless a wall stands between. */
    Py_ssize_t posts = 0;
    for (Py_ssize_t k = 0; k < near->n; k++)
        if (boxes->material[near->index[k]] == POST_MATERIAL) posts++;
    double profile_sigma = dmax(o->half_angle / 2, 1e-9);
    /* the beams' axes, for the glint's cone test (a cone past 90 degrees tests nothing) */
    double cos_half = o->half_angle < 1.5 ? cos(o->half_angle) : -2.0;
    double beam_x[4], beam_y[4];
    for (int i = 0; i < 4; i++) {
        beam_x[i] = cos(beam[i]);
        beam_y[i] = sin(beam[i]);
    }
    for (int i = 0; i < 4; i++) {
        double glint = 0.0;
        for (int normal_x = 1; normal_x >= 0; normal_x--) {
            for (Py_ssize_t k = 0; k < near->n && posts; k++) {
                Py_ssize_t b = near->index[k];
                if (boxes->material[b] != POST_MATERIAL) continue;
                double n_lo = normal_x ? boxes->lo_x[b] : boxes->lo_y[b];
                double n_hi = normal_x ? boxes->hi_x[b] : boxes->hi_y[b];
                double t_lo = normal_x ? boxes->lo_y[b] : boxes->lo_x[b];
                double t_hi = normal_x ? boxes->hi_y[b] : boxes->hi_x[b];
                double s_n = normal_x ? sx[i] : sy[i];
                double s_t = normal_x ? sy[i] : sx[i];
                int beyond = s_n > n_hi;
                double d = beyond ? s_n - n_hi : n_lo - s_n;
                double face_n = beyond ? n_hi : n_lo;
                double t = dmin(dmax(s_t, t_lo), t_hi);
                double u = fabs(s_t - t);
                double gx = normal_x ? face_n : t, gy = normal_x ? t : face_n;
                /* the sensor behind this face, or the face out of range: no glint */
                if (!(d > 0) || d > o->max_range) continue;
                double vx = gx - sx[i], vy = gy - sy[i];
                /* A face well outside the beam has no profile (weight exactly 0): skipped
                 * before the trigonometry; near the cone's edge the exact test decides. */
                double along = vx * beam_x[i] + vy * beam_y[i];
                if (along < (cos_half - 1e-9) * sqrt(vx * vx + vy * vy)) continue;
                double dist = hypot(d, u);
                if (!(dist <= o->max_range)) continue;
                double aim = atan2(vy, vx);
                double a = aim - beam[i];
                double off_axis = atan2(sin(a), cos(a));
                if (!(fabs(off_axis) <= o->half_angle)) continue;
                double q_off = off_axis / profile_sigma;
                double profile = exp(-0.5 * (q_off * q_off));
                double q = atan2(u, d) / o->specular_width;
                double lobe = exp(-0.5 * (q * q));
                double fade = pow(o->glint_range / dmax(dist, 1e-3), 3.0);
                double weight = lobe * profile * fade;
                if (weight > 1e-4) { /* worth a line of sight: a wall between blocks it */
                    Hit hit = trace(boxes, near, sx[0], sy[0], sx[i], sy[i], aim, &spec);
                    if (hit.distance_m < dist - 1e-3) weight = 0.0;
                }
                glint += weight;
            }
        }
        double glint_td_us = o->post_mean * exp(o->glint_sigma * z[i]);
        current[i] = current[i] + glint / glint_td_us;
    }
}

/* the timer (digitise): noise, then whole ticks from a random phase, clipped */
static inline double timer_td(double td, double z, double phase, double timeout, double noise,
                              double res) {
    double noisy = dmin(td, timeout) + noise * z;
    double ticks = floor((noisy + phase) / res) * res;
    return td >= timeout ? timeout : dmin(dmax(ticks, 0.0), timeout);
}

static inline double inverse(double v) { return v != 0.0 ? 1.0 / v : INFINITY; }

/* Optics.set_reading(gain0..3, ambient_td0..3, timeout_us, read_noise_us, resolution_us,
 * charge_time_us): the constants of read_on. */
static PyObject *Optics_set_reading(OpticsObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 12) {
        PyErr_SetString(PyExc_TypeError,
                        "set_reading(4 gains, 4 ambient_td_us, timeout_us, read_noise_us, "
                        "resolution_us, charge_time_us)");
        return NULL;
    }
    int failed = 0;
    for (int i = 0; i < 4; i++) {
        self->gain[i] = arg(args, i, &failed);
        self->ambient_td[i] = arg(args, 4 + i, &failed);
    }
    self->timeout = arg(args, 8, &failed);
    self->read_noise = arg(args, 9, &failed);
    self->resolution = arg(args, 10, &failed);
    self->charge = arg(args, 11, &failed);
    if (failed) return NULL;
    self->has_reading = 1;
    Py_RETURN_NONE;
}

/* ReflectanceArray.read in "on" mode under steady light, its td quantised to whole us as
 * Simulator._sense does: each sensor's td into out; the read's duration. z: 8 standard
 * normal draws (the glint's four, then the timer's noise), u: 4 uniform draws in [0, 1)
 * (the timer's phases, in ticks). */
static double read_on(const OpticsObject *self, BoxesObject *boxes, double px, double py,
                      double theta, const double z[8], const double u[4], long out[4]) {
    double current[4], td[4];
    optics_current(&self->o, boxes, px, py, theta, z, current);
    double slowest = 0.0;
    for (int i = 0; i < 4; i++) {
        double total = inverse(self->gain[i] * current[i] + inverse(self->ambient_td[i]));
        td[i] = timer_td(total, z[4 + i], self->resolution * u[i], self->timeout,
                         self->read_noise, self->resolution);
        slowest = i ? dmax(slowest, td[i]) : td[i];
        out[i] = (long)nearbyint(td[i]);
    }
    return self->charge + dmin(slowest, self->timeout);
}

static PyMethodDef Optics_methods[] = {
    {"set_reading", (PyCFunction)(void (*)(void))Optics_set_reading, METH_FASTCALL,
     "set_reading(4 gains, 4 ambient_td_us, timeout_us, read_noise_us, resolution_us, "
     "charge_time_us)"},
    {"current", (PyCFunction)(void (*)(void))Optics_current, METH_FASTCALL,
     "current(boxes, x_m, y_m, theta_rad, z0, z1, z2, z3) -> the 4 sensors' reflected "
     "currents (1/us, nominal gain)"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject OpticsType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "mazebot_lab.sim._kernels.Optics",
    .tp_basicsize = sizeof(OpticsObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The reflective sensors' optics: Optics(params), params as "
              "reflectance.optics_params gives them.",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Optics_init,
    .tp_methods = Optics_methods,
};

/* Boxes.trace(x_m, y_m, angle_rad, x0_m, y0_m, max_range_m, wide_reach) -> (distance, material,
 * cos_incidence) of one ray, the near block around (x0, y0). For the tests. */
static PyObject *Boxes_trace(BoxesObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 7) {
        PyErr_SetString(PyExc_TypeError,
                        "trace(x_m, y_m, angle_rad, x0_m, y0_m, max_range_m, wide_reach)");
        return NULL;
    }
    int failed = 0;
    double x = arg(args, 0, &failed), y = arg(args, 1, &failed), angle = arg(args, 2, &failed);
    double x0 = arg(args, 3, &failed), y0 = arg(args, 4, &failed);
    TraceSpec spec = {arg(args, 5, &failed), (int)arg(args, 6, &failed)};
    if (failed) return NULL;
    const Block *near = block_at(self, &self->near, x0, y0, 1);
    Hit hit = trace(self, near, x0, y0, x, y, angle, &spec);
    return Py_BuildValue("(dld)", hit.distance_m, hit.material, hit.cos_incidence);
}

static PyMethodDef Boxes_methods[] = {
    {"trace", (PyCFunction)(void (*)(void))Boxes_trace, METH_FASTCALL,
     "trace(x_m, y_m, angle_rad, x0_m, y0_m, max_range_m, wide_reach) -> (distance_m, "
     "material, cos_incidence)"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject BoxesType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "mazebot_lab.sim._kernels.Boxes",
    .tp_basicsize = sizeof(BoxesObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The maze's static boxes: Boxes(lo_x, lo_y, hi_x, hi_y, material, cell_m).",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Boxes_init,
    .tp_dealloc = (destructor)Boxes_dealloc,
    .tp_methods = Boxes_methods,
};

/* ---------------------------------------------------------------- the timer */

/* digitise(td0..td3, z0..z3, phase0..phase3, timeout_us, read_noise_us, resolution_us):
 * noise, then the timer counting whole ticks from a random phase, clipped to [0, timeout];
 * a td at or past the timeout reads exactly the timeout. */
static PyObject *digitise(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    if (nargs != 15) {
        PyErr_SetString(PyExc_TypeError,
                        "digitise(4 td_us, 4 z, 4 phase_us, timeout_us, read_noise_us, "
                        "resolution_us)");
        return NULL;
    }
    int failed = 0;
    double timeout = arg(args, 12, &failed), noise = arg(args, 13, &failed);
    double res = arg(args, 14, &failed);
    double out[4];
    for (int i = 0; i < 4; i++) {
        double td = arg(args, i, &failed), z = arg(args, 4 + i, &failed);
        double phase = arg(args, 8 + i, &failed);
        out[i] = timer_td(td, z, phase, timeout, noise, res);
    }
    if (failed) return NULL;
    return Py_BuildValue("(dddd)", out[0], out[1], out[2], out[3]);
}

/* ---------------------------------------------------------------- the magnetometer */

/* The dipoles' summed field at p in uT, mu0 / (4 pi) (3 (m . r) r / r^5 - m / r^3); pos and
 * mom n x 3. Summed as (3 m.r / r^5) against r and 1 / r^3 against m, numpy's two
 * products. */
static void dipole_sum(const double *r0, const double *m, Py_ssize_t n, const double p[3],
                       double out[3]) {
    double a[3] = {0.0, 0.0, 0.0}, b[3] = {0.0, 0.0, 0.0};
    for (Py_ssize_t j = 0; j < n; j++) {
        double r[3] = {p[0] - r0[3 * j], p[1] - r0[3 * j + 1], p[2] - r0[3 * j + 2]};
        double inv_r2 = 1.0 / (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        double inv_r3 = inv_r2 * sqrt(inv_r2);
        double m_dot_r = r[0] * m[3 * j] + r[1] * m[3 * j + 1] + r[2] * m[3 * j + 2];
        double s = 3.0 * m_dot_r * inv_r3 * inv_r2;
        for (int k = 0; k < 3; k++) {
            a[k] += s * r[k];
            b[k] += inv_r3 * m[3 * j + k];
        }
    }
    const double scale = 1.0e-7 * 1.0e6; /* mu0 / 4 pi in T m / A, T to uT */
    for (int k = 0; k < 3; k++) out[k] = scale * (a[k] - b[k]);
}

/* The positions and moments of N dipoles, float64 buffers of N x 3; 0 or -1 (error set). */
static int get_dipoles(PyObject *positions, PyObject *moments, Py_buffer *pos, Py_buffer *mom) {
    if (PyObject_GetBuffer(positions, pos, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return -1;
    if (PyObject_GetBuffer(moments, mom, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) {
        PyBuffer_Release(pos);
        return -1;
    }
    if (!is_float64(pos) || !is_float64(mom) || pos->len != mom->len ||
        pos->len % 24) {
        PyBuffer_Release(pos);
        PyBuffer_Release(mom);
        PyErr_SetString(PyExc_ValueError, "positions and moments must be float64 N x 3");
        return -1;
    }
    return 0;
}

/* dipole_field_uT(positions, moments, x, y, z) -> (bx, by, bz): the dipoles' summed field
 * at (x, y, z), uT. */
static PyObject *dipole_field_uT(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, "dipole_field_uT(positions, moments, x, y, z)");
        return NULL;
    }
    int failed = 0;
    double p[3] = {arg(args, 2, &failed), arg(args, 3, &failed), arg(args, 4, &failed)};
    if (failed) return NULL;
    Py_buffer pos, mom;
    if (get_dipoles(args[0], args[1], &pos, &mom) < 0) return NULL;
    double field[3];
    dipole_sum(pos.buf, mom.buf, pos.len / 24, p, field);
    PyBuffer_Release(&pos);
    PyBuffer_Release(&mom);
    return Py_BuildValue("(ddd)", field[0], field[1], field[2]);
}

/* magnetometer_reading's sums: constants k (its 18), the n dipoles near the sensor */
static void magnetometer_core(const double k[18], const double *pos, const double *mom,
                              Py_ssize_t n, double x, double y, double c, double s,
                              const double z[3], double out[3]) {
    const double *earth = k + 1, *axes = k + 4, *offset = k + 13;
    double noise = k[16], lim = k[17];
    double b[3] = {earth[0], earth[1], earth[2]};
    if (n) {
        double p[3] = {x, y, k[0]}, field[3];
        dipole_sum(pos, mom, n, p, field);
        for (int i = 0; i < 3; i++) b[i] = b[i] + field[i];
    }
    double robot[3] = {b[0] * c + b[1] * s, -b[0] * s + b[1] * c, b[2]};
    for (int i = 0; i < 3; i++) {
        double v = 0.0;
        for (int j = 0; j < 3; j++) v += axes[3 * i + j] * robot[j];
        v = v + offset[i] + noise * z[i];
        out[i] = dmin(dmax(v, -lim), lim);
    }
}

/* magnetometer_reading(positions, moments, x, y, cos_t, sin_t, constants, z0, z1, z2) ->
 * (x_uT, y_uT, z_uT): Magnetometer.read at the sensor's point (x, y) for a robot heading
 * of cos_t, sin_t: Earth's field plus the dipoles', turned into the robot's frame and the
 * sensor's axes, plus the offset and noise_uT * z, clipped to +-range. constants: height,
 * the earth field (3), the axes' rows (9), the offset (3), noise_uT, range_uT. */
static PyObject *magnetometer_reading(PyObject *module, PyObject *const *args,
                                      Py_ssize_t nargs) {
    (void)module;
    if (nargs != 10) {
        PyErr_SetString(PyExc_TypeError,
                        "magnetometer_reading(positions, moments, x, y, cos_t, sin_t, "
                        "constants, z0, z1, z2)");
        return NULL;
    }
    int failed = 0;
    double x = arg(args, 2, &failed), y = arg(args, 3, &failed);
    double c = arg(args, 4, &failed), s = arg(args, 5, &failed);
    double z[3] = {arg(args, 7, &failed), arg(args, 8, &failed), arg(args, 9, &failed)};
    if (failed) return NULL;
    PyObject *fast = PySequence_Fast(args[6], "constants must be a sequence of numbers");
    if (!fast) return NULL;
    if (PySequence_Fast_GET_SIZE(fast) != 18) {
        Py_DECREF(fast);
        PyErr_SetString(PyExc_ValueError, "constants must be 18 numbers");
        return NULL;
    }
    double k[18];
    PyObject **items = PySequence_Fast_ITEMS(fast);
    for (int i = 0; i < 18; i++) k[i] = arg(items, i, &failed);
    Py_DECREF(fast);
    if (failed) return NULL;
    Py_buffer pos, mom;
    if (get_dipoles(args[0], args[1], &pos, &mom) < 0) return NULL;
    double out[3];
    magnetometer_core(k, pos.buf, mom.buf, pos.len / 24, x, y, c, s, z, out);
    PyBuffer_Release(&pos);
    PyBuffer_Release(&mom);
    return Py_BuildValue("(ddd)", out[0], out[1], out[2]);
}

/* ---------------------------------------------------------------- the physics steps */

#define MAX_SUBSTEPS 1024 /* physics steps in one control period (simulator.MAX_SUBSTEPS) */

/* A sequence of at most MAX_SUBSTEPS numbers (a list, a tuple, a numpy array) into out;
 * its length, or -1 with the error set. */
static Py_ssize_t read_speeds(PyObject *obj, const char *name, double *out) {
    PyObject *fast = PySequence_Fast(obj, "speeds must be a sequence of numbers");
    if (!fast) return -1;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
    if (n < 1 || n > MAX_SUBSTEPS) {
        Py_DECREF(fast);
        PyErr_Format(PyExc_ValueError, "%s must hold 1 to %d speeds, not %zd", name, MAX_SUBSTEPS,
                     n);
        return -1;
    }
    PyObject **items = PySequence_Fast_ITEMS(fast);
    int failed = 0;
    for (Py_ssize_t i = 0; i < n; i++) out[i] = arg(items, i, &failed);
    Py_DECREF(fast);
    return failed ? -1 : n;
}


typedef struct {
    double x, y;
} cpVect;
typedef void (*space_step_fn)(void *space, double dt);
typedef double (*body_get_double_fn)(const void *body);
typedef void (*body_set_double_fn)(void *body, double value);
typedef cpVect (*body_get_vect_fn)(const void *body);
typedef void (*body_set_vect_fn)(void *body, cpVect value);

typedef struct {
    space_step_fn step;
    body_get_double_fn get_angle;
    body_set_vect_fn set_velocity;
    body_set_double_fn set_angular;
    body_get_vect_fn get_velocity;
    body_get_double_fn get_angular;
} Chipmunk;

/* RobotBody.drive's steps: one physics step per pair of rim speeds, the body's clock t_s
 * advanced before each; each wheel's ground speed into ground_left, ground_right (either
 * may be NULL). -1 if a collision callback raised (the error is set). */
static int drive_core(const Chipmunk *cp, void *space, void *body, void *control,
                      const double *vl, const double *vr, Py_ssize_t n, double dt,
                      double half_track, double *t_s, double *ground_left,
                      double *ground_right) {
    for (Py_ssize_t i = 0; i < n; i++) {
        double angle = cp->get_angle(body);
        double cos_a = cos(angle), sin_a = sin(angle);
        double v = (vl[i] + vr[i]) * 0.5;
        cp->set_velocity(control, (cpVect){v * cos_a, v * sin_a});
        cp->set_angular(control, (vr[i] - vl[i]) / (2 * half_track));
        *t_s += dt;
        cp->step(space, dt);
        if (PyErr_Occurred()) return -1;
        if (ground_left) {
            cpVect vel = cp->get_velocity(body);
            double forward = vel.x * cos_a + vel.y * sin_a;
            double spin = cp->get_angular(body) * half_track;
            ground_left[i] = forward - spin;
            ground_right[i] = forward + spin;
        }
    }
    return 0;
}

static int chipmunk_arg(PyObject *seq, Chipmunk *cp) {
    PyObject *fast = PySequence_Fast(seq, "functions must be a sequence");
    if (!fast) return -1;
    if (PySequence_Fast_GET_SIZE(fast) != 6) {
        Py_DECREF(fast);
        PyErr_SetString(PyExc_ValueError, "functions must hold 6 addresses");
        return -1;
    }
    int failed = 0;
    void *fn[6];
    for (int i = 0; i < 6; i++) {
        fn[i] = PyLong_AsVoidPtr(PySequence_Fast_GET_ITEM(fast, i));
        if (!fn[i]) failed = 1;
    }
    Py_DECREF(fast);
    if (failed) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "a null pointer");
        return -1;
    }
    cp->step = (space_step_fn)(uintptr_t)fn[0];
    cp->get_angle = (body_get_double_fn)(uintptr_t)fn[1];
    cp->set_velocity = (body_set_vect_fn)(uintptr_t)fn[2];
    cp->set_angular = (body_set_double_fn)(uintptr_t)fn[3];
    cp->get_velocity = (body_get_vect_fn)(uintptr_t)fn[4];
    cp->get_angular = (body_get_double_fn)(uintptr_t)fn[5];
    return 0;
}

static void *pointer_arg(PyObject *obj, int *failed) {
    void *p = PyLong_AsVoidPtr(obj);
    if (!p) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "a null pointer");
        *failed = 1;
    }
    return p;
}

/* drive(functions, space, body, control, left, right, dt_s, half_track_m, t_s) ->
 * (t_s, ground_left, ground_right): RobotBody.drive's steps. functions: the addresses of
 * Chipmunk's cpSpaceStep, cpBodyGetAngle, cpBodySetVelocity, cpBodySetAngularVelocity,
 * cpBodyGetVelocity, cpBodyGetAngularVelocity; space, body, control: their addresses;
 * left, right: rim speeds per step (sequences of numbers, m/s); t_s: the body's clock, a
 * writable float64 buffer of one, advanced before each step (collision callbacks read it).
 * Collision callbacks run inside cpSpaceStep as they do under pymunk's Space.step. */
static PyObject *drive(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    if (nargs != 9) {
        PyErr_SetString(PyExc_TypeError,
                        "drive(functions, space, body, control, left, right, dt_s, "
                        "half_track_m, clock)");
        return NULL;
    }
    Chipmunk cp;
    if (chipmunk_arg(args[0], &cp) < 0) return NULL;
    int failed = 0;
    void *space = pointer_arg(args[1], &failed);
    void *body = pointer_arg(args[2], &failed);
    void *control = pointer_arg(args[3], &failed);
    double dt = arg(args, 6, &failed), half_track = arg(args, 7, &failed);
    if (failed) return NULL;

    double vl[MAX_SUBSTEPS], vr[MAX_SUBSTEPS];
    Py_ssize_t n = read_speeds(args[4], "left", vl);
    if (n < 0) return NULL;
    if (read_speeds(args[5], "right", vr) != n) {
        if (!PyErr_Occurred())
            PyErr_SetString(PyExc_ValueError, "left and right must hold as many speeds");
        return NULL;
    }
    Py_buffer clock;
    if (PyObject_GetBuffer(args[8], &clock, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE) <
        0)
        return NULL;
    PyObject *result = NULL, *ground_left = NULL, *ground_right = NULL;
    if (!is_float64(&clock) || clock.len != 8) {
        PyErr_SetString(PyExc_ValueError, "clock must be one writable float64");
        goto done;
    }
    ground_left = PyList_New(n);
    ground_right = PyList_New(n);
    if (!ground_left || !ground_right) goto done;
    double gl_m[MAX_SUBSTEPS], gr_m[MAX_SUBSTEPS];
    if (drive_core(&cp, space, body, control, vl, vr, n, dt, half_track, clock.buf, gl_m, gr_m) <
        0)
        goto done; /* a collision callback failed */
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *gl = PyFloat_FromDouble(gl_m[i]);
        PyObject *gr = PyFloat_FromDouble(gr_m[i]);
        if (!gl || !gr) {
            Py_XDECREF(gl);
            Py_XDECREF(gr);
            goto done;
        }
        PyList_SET_ITEM(ground_left, i, gl);
        PyList_SET_ITEM(ground_right, i, gr);
    }
    result = PyTuple_Pack(2, ground_left, ground_right);
done:
    Py_XDECREF(ground_left);
    Py_XDECREF(ground_right);
    PyBuffer_Release(&clock);
    return result;
}


/* ---------------------------------------------------------------- the wheel encoders */

/* np.interp at x over strictly increasing xp (n points): the end values outside, an exact
 * point's own value, else the slope from the point below. */
static double interp(double x, const double *xp, const double *fp, Py_ssize_t n) {
    if (x > xp[n - 1]) return fp[n - 1];
    if (x < xp[0]) return fp[0];
    Py_ssize_t lo = 0, hi = n - 1; /* the last j with xp[j] <= x */
    while (hi - lo > 1) {
        Py_ssize_t mid = (lo + hi) / 2;
        if (xp[mid] <= x) lo = mid;
        else hi = mid;
    }
    Py_ssize_t j = xp[hi] <= x ? hi : lo;
    if (j == n - 1 || xp[j] == x) return fp[j];
    double slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]);
    return slope * (x - xp[j]) + fp[j];
}

static inline int disc_pin(double travel_m, double per_m) {
    return (int)((int64_t)floor(travel_m * per_m) & 1);
}

/* One wheel's encoder polled over a period: v, its rim speed over each of the n physics
 * steps (m/s); start, its travel before (disc phase included). The main loop polls every
 * 1 / rate from resume, and a pin change since the last poll counts one pulse (*pin, *count
 * updated). Returns the travel after. */
static double poll_core(const double *v, Py_ssize_t n, double dt, double start, double per_m,
                        int *pin, long long *count, double t0, double t1, double rate,
                        double resume) {
    double total = 0.0, lowest = v[0], highest = v[0];
    for (Py_ssize_t i = 0; i < n; i++) {
        total += v[i];
        lowest = dmin(lowest, v[i]);
        highest = dmax(highest, v[i]);
    }
    double end = start + total * dt, low, high;
    if (lowest >= 0.0 || highest <= 0.0) { /* one way */
        low = dmin(start, end);
        high = dmax(start, end);
    } else {
        double reach = 0.0;
        for (Py_ssize_t i = 0; i < n; i++) reach += fabs(v[i]);
        reach *= dt;
        low = start - reach;
        high = start + reach;
    }
    double segment = floor(low * per_m);
    if (segment == floor(high * per_m) && disc_pin(low, per_m) == *pin) {
        /* No segment edge passed, and the last poll saw the pin as it is: nothing to count. */
        return end;
    }
    double path[MAX_SUBSTEPS + 1], offsets[MAX_SUBSTEPS + 1];
    double sum = 0.0;
    path[0] = 0.0 * dt + start;
    offsets[0] = 0.0;
    for (Py_ssize_t i = 0; i < n; i++) {
        sum += v[i];
        path[i + 1] = sum * dt + start;
        offsets[i + 1] = (double)(i + 1) * dt;
    }
    /* encoders.poll_times_s: every 1 / rate from resume, in (t0, t1] */
    long long first = (long long)floor((t0 - resume) * rate + 1e-9) + 1;
    if (first < 0) first = 0;
    long long last = (long long)floor((t1 - resume) * rate + 1e-9);
    for (long long k = first; k <= last; k++) {
        double at = resume + (double)k / rate - t0;
        int seen = disc_pin(interp(at, offsets, path, n + 1), per_m);
        if (seen != *pin) (*count)++;
        *pin = seen;
    }
    return path[n];
}


/* poll_encoder(rim, dt_s, start_m, per_m, pin, count, t0_s, t1_s, poll_rate_hz, resume_s)
 * -> (travel_m, pin, count): Simulator._poll_encoders for one wheel. rim: the rim's speed
 * over each physics step of the period (a sequence of numbers, m/s); start_m its travel before
 * (disc phase included); the main loop polls every 1 / poll_rate_hz from resume_s, and a
 * pin change since the last poll counts one pulse. */
static PyObject *poll_encoder(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    if (nargs != 10) {
        PyErr_SetString(PyExc_TypeError,
                        "poll_encoder(rim, dt_s, start_m, per_m, pin, count, t0_s, t1_s, "
                        "poll_rate_hz, resume_s)");
        return NULL;
    }
    int failed = 0;
    double dt = arg(args, 1, &failed), start = arg(args, 2, &failed);
    double per_m = arg(args, 3, &failed);
    long pin = PyLong_AsLong(args[4]);
    if (pin == -1 && PyErr_Occurred()) failed = 1;
    long long count = PyLong_AsLongLong(args[5]);
    if (count == -1 && PyErr_Occurred()) failed = 1;
    double t0 = arg(args, 6, &failed), t1 = arg(args, 7, &failed);
    double rate = arg(args, 8, &failed), resume = arg(args, 9, &failed);
    if (failed) return NULL;
    double v[MAX_SUBSTEPS];
    Py_ssize_t n = read_speeds(args[0], "rim", v);
    if (n < 0) return NULL;
    int pin_now = (int)pin;
    double travel = poll_core(v, n, dt, start, per_m, &pin_now, &count, t0, t1, rate, resume);
    return Py_BuildValue("(diL)", travel, pin_now, count);
}


/* ---------------------------------------------------------------- a whole control period */

#define NO_LIMIT (-1) /* robot.frames.NO_LIMIT */
#define DUTY_MAX 255  /* sim.motors.DUTY_MAX */

/* The state a control period starts from and ends in: the motors' rim speeds, each wheel's
 * signed rim travel, the encoders' pins and counts, the physics steps since reset. */
typedef struct {
    double v[2], travel[2];
    int pin[2];
    long long count[2];
    long long step_index;
} PeriodState;

/* Period(functions, space, body, control, clock, constants): Simulator._advance and the
 * pulse-limit loop of Simulator.step_control for one control period in one call (the
 * motor model, RobotBody.drive's steps, both encoders' polls). functions, space, body,
 * control, clock: as for drive. constants, in order: substeps, dt_s, half_track_m,
 * ground_share, dead_zone_duty, max_wheel_speed_mps * battery_level, left_gain,
 * right_gain, decay (exp(-dt_s / time_constant_s)), coast_decay (the same with
 * coast_time_constant_s), segments_per_m, poll_rate_hz, max_pulses_per_period. */
typedef struct {
    PyObject_HEAD
    Chipmunk cp;
    void *space, *body, *control;
    PyObject *clock_owner;
    Py_buffer clock;
    int has_clock;
    int substeps;
    double dt, half_track, share, dead_zone, top, gain[2], decay, coast_decay, per_m, rate;
    long long reach;
    /* the sensors (set_sensing): the body's position, the reflective sensors' optics and
     * the maze's boxes, the magnetometer's dipoles (n, with their cells), constants and
     * mount */
    int has_sensing;
    body_get_vect_fn get_position;
    OpticsObject *optics;
    BoxesObject *boxes;
    Py_ssize_t n_dipoles;
    double *dipole_pos, *dipole_mom, *near_pos, *near_mom;
    long long *dipole_cx, *dipole_cy;
    double mag[18], mount_x, mount_y, cell_m;
    long long reach_cells;
    /* the dipoles within reach of the cell the sensor was last in (near_pos, near_mom):
     * near_n of them, for cell (near_cx, near_cy); near_n -1: none gathered yet */
    long long near_cx, near_cy;
    Py_ssize_t near_n;
    /* the run's random numbers (set_random): its numpy bit generator */
    PyObject *bit_generator;
    bitgen_t *bitgen;
    /* the state step_frame steps from and leaves, held here (read and set as state,
     * step_index, resume_s and camera_frames; zero until set) */
    PeriodState held;
    double held_resume;
    long long camera_frames;
    /* set_frames: what step_frame makes its answer of */
    PyObject *frame_type, *frame_names, *pose_type;
    double camera_rate, read_time_us;
} PeriodObject;

static void period_free_sensing(PeriodObject *self) {
    Py_CLEAR(self->optics);
    Py_CLEAR(self->boxes);
    PyMem_Free(self->dipole_pos);
    PyMem_Free(self->dipole_mom);
    PyMem_Free(self->near_pos);
    PyMem_Free(self->near_mom);
    PyMem_Free(self->dipole_cx);
    PyMem_Free(self->dipole_cy);
    self->dipole_pos = self->dipole_mom = self->near_pos = self->near_mom = NULL;
    self->dipole_cx = self->dipole_cy = NULL;
    self->n_dipoles = 0;
    self->near_n = -1;
    self->has_sensing = 0;
}

static void Period_dealloc(PeriodObject *self) {
    period_free_sensing(self);
    Py_XDECREF(self->bit_generator);
    Py_XDECREF(self->frame_type);
    Py_XDECREF(self->frame_names);
    Py_XDECREF(self->pose_type);
    if (self->has_clock) PyBuffer_Release(&self->clock);
    Py_XDECREF(self->clock_owner);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int Period_init(PeriodObject *self, PyObject *args, PyObject *kwds) {
    PyObject *functions, *space, *body, *control, *clock, *constants;
    if (kwds && PyDict_Size(kwds)) {
        PyErr_SetString(PyExc_TypeError, "Period takes no keyword arguments");
        return -1;
    }
    if (!PyArg_ParseTuple(args, "OOOOOO", &functions, &space, &body, &control, &clock,
                          &constants))
        return -1;
    if (chipmunk_arg(functions, &self->cp) < 0) return -1;
    int failed = 0;
    self->space = pointer_arg(space, &failed);
    self->body = pointer_arg(body, &failed);
    self->control = pointer_arg(control, &failed);
    if (failed) return -1;
    PyObject *fast = PySequence_Fast(constants, "constants must be a sequence");
    if (!fast) return -1;
    if (PySequence_Fast_GET_SIZE(fast) != 13) {
        Py_DECREF(fast);
        PyErr_SetString(PyExc_ValueError, "constants must hold 13 numbers");
        return -1;
    }
    PyObject **c = PySequence_Fast_ITEMS(fast);
    double substeps = arg(c, 0, &failed);
    self->dt = arg(c, 1, &failed);
    self->half_track = arg(c, 2, &failed);
    self->share = arg(c, 3, &failed);
    self->dead_zone = arg(c, 4, &failed);
    self->top = arg(c, 5, &failed);
    self->gain[0] = arg(c, 6, &failed);
    self->gain[1] = arg(c, 7, &failed);
    self->decay = arg(c, 8, &failed);
    self->coast_decay = arg(c, 9, &failed);
    self->per_m = arg(c, 10, &failed);
    self->rate = arg(c, 11, &failed);
    double reach = arg(c, 12, &failed);
    Py_DECREF(fast);
    if (failed) return -1;
    if (!(substeps >= 1 && substeps <= MAX_SUBSTEPS && substeps == floor(substeps))) {
        PyErr_Format(PyExc_ValueError, "substeps must be a whole number from 1 to %d",
                     MAX_SUBSTEPS);
        return -1;
    }
    self->substeps = (int)substeps;
    self->reach = (long long)reach;
    if (self->has_clock) {
        PyBuffer_Release(&self->clock);
        self->has_clock = 0;
    }
    if (PyObject_GetBuffer(clock, &self->clock,
                           PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE) < 0)
        return -1;
    self->has_clock = 1;
    if (!is_float64(&self->clock) || self->clock.len != 8) {
        PyErr_SetString(PyExc_ValueError, "clock must be one writable float64");
        return -1;
    }
    Py_INCREF(clock);
    Py_XSETREF(self->clock_owner, clock);
    return 0;
}

/* sim.motors.target_speed_mps: the steady rim speed for a duty and direction, m/s */
static double target_speed(const PeriodObject *p, long duty, long rd, int side) {
    if ((double)duty <= p->dead_zone) return 0.0;
    double fraction = ((double)duty - p->dead_zone) / ((double)DUTY_MAX - p->dead_zone);
    double speed = p->top * p->gain[side] * fraction;
    return rd == 1 ? speed : -speed;
}

/* sim.motors._side_speeds: the speed after each of n steps holding duty, rd */
static double side_speeds(const PeriodObject *p, double v, long duty, long rd, int side,
                          Py_ssize_t n, double *out) {
    double decay = duty == 0 ? p->coast_decay : p->decay;
    double target = target_speed(p, duty, rd, side);
    for (Py_ssize_t i = 0; i < n; i++) {
        v = target + (v - target) * decay;
        out[i] = v;
    }
    return v;
}

/* Simulator._advance: hold duties for n steps from the state's step */
static int advance(PeriodObject *p, PeriodState *st, const long duty[2], const long rd[2],
                   Py_ssize_t n, double resume) {
    double rim[2][MAX_SUBSTEPS], ground[2][MAX_SUBSTEPS];
    double t0 = (double)st->step_index * p->dt;
    for (int side = 0; side < 2; side++) {
        st->v[side] = side_speeds(p, st->v[side], duty[side], rd[side], side, n, rim[side]);
        for (Py_ssize_t i = 0; i < n; i++) ground[side][i] = rim[side][i] * p->share;
    }
    double *clock = p->clock.buf;
    *clock = t0;
    if (drive_core(&p->cp, p->space, p->body, p->control, ground[0], ground[1], n, p->dt,
                   p->half_track, clock, NULL, NULL) < 0)
        return -1;
    st->step_index += n;
    double t1 = (double)st->step_index * p->dt;
    for (int side = 0; side < 2; side++)
        st->travel[side] = poll_core(rim[side], n, p->dt, st->travel[side], p->per_m,
                                     &st->pin[side], &st->count[side], t0, t1, p->rate, resume);
    return 0;
}

static long long long_arg(PyObject *const *args, Py_ssize_t i, int *failed) {
    long long v = PyLong_AsLongLong(args[i]);
    if (v == -1 && PyErr_Occurred()) *failed = 1;
    return v;
}

/* run(duty_left, duty_right, dir_left, dir_right, stop_left_at, stop_right_at, stop_sum_at,
 *     v_left, v_right, travel_left, travel_right, pin_left, count_left, pin_right,
 *     count_right, step_index, resume_s)
 * -> (v_left, v_right, travel_left, travel_right, pin_left, count_left, pin_right,
 *     count_right, step_index): one control period holding the command. */
static int period_state_args(PeriodObject *self, PyObject *const *args, long duty[2],
                             long rd[2], long long stops[3], PeriodState *st, double *resume) {
    (void)self;
    int failed = 0;
    duty[0] = (long)long_arg(args, 0, &failed);
    duty[1] = (long)long_arg(args, 1, &failed);
    rd[0] = (long)long_arg(args, 2, &failed);
    rd[1] = (long)long_arg(args, 3, &failed);
    for (int i = 0; i < 3; i++) stops[i] = long_arg(args, 4 + i, &failed);
    st->v[0] = arg(args, 7, &failed);
    st->v[1] = arg(args, 8, &failed);
    st->travel[0] = arg(args, 9, &failed);
    st->travel[1] = arg(args, 10, &failed);
    st->pin[0] = (int)long_arg(args, 11, &failed);
    st->count[0] = long_arg(args, 12, &failed);
    st->pin[1] = (int)long_arg(args, 13, &failed);
    st->count[1] = long_arg(args, 14, &failed);
    st->step_index = long_arg(args, 15, &failed);
    *resume = arg(args, 16, &failed);
    return failed ? -1 : 0;
}

/* one control period holding the command: Simulator._run_period_reference */
static int period_advance(PeriodObject *self, PeriodState *st, const long duty[2],
                          const long rd[2], const long long stops[3], double resume) {
    long long stop_l = stops[0], stop_r = stops[1], stop_sum = stops[2];
    long long reach = self->reach;
    int has_limits = stop_l > NO_LIMIT || stop_r > NO_LIMIT || stop_sum > NO_LIMIT;
    int in_reach = (NO_LIMIT < stop_l && stop_l <= st->count[0] + reach) ||
                   (NO_LIMIT < stop_r && stop_r <= st->count[1] + reach) ||
                   (NO_LIMIT < stop_sum && stop_sum <= st->count[0] + st->count[1] + 2 * reach);
    if (!(has_limits && in_reach)) return advance(self, st, duty, rd, self->substeps, resume);
    /* step_control's loop: one step at a time, a wheel's duty cut to 0 after the step in
     * which its count reached its limit (MotorCommand.cut) */
    for (int k = 0; k < self->substeps; k++) {
        long long left = st->count[0], right = st->count[1];
        int cut_sum = NO_LIMIT < stop_sum && stop_sum <= left + right;
        long now[2] = {duty[0], duty[1]};
        if (cut_sum || (NO_LIMIT < stop_l && stop_l <= left)) now[0] = 0;
        if (cut_sum || (NO_LIMIT < stop_r && stop_r <= right)) now[1] = 0;
        if (advance(self, st, now, rd, 1, resume) < 0) return -1;
    }
    return 0;
}

/* run(duty_left, duty_right, dir_left, dir_right, stop_left_at, stop_right_at, stop_sum_at,
 *     v_left, v_right, travel_left, travel_right, pin_left, count_left, pin_right,
 *     count_right, step_index, resume_s)
 * -> (v_left, v_right, travel_left, travel_right, pin_left, count_left, pin_right,
 *     count_right, step_index): one control period holding the command. */
static PyObject *Period_run(PeriodObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 17) {
        PyErr_SetString(PyExc_TypeError, "run takes 17 arguments (see _kernels.c)");
        return NULL;
    }
    long duty[2], rd[2];
    long long stops[3];
    PeriodState st;
    double resume;
    if (period_state_args(self, args, duty, rd, stops, &st, &resume) < 0) return NULL;
    if (period_advance(self, &st, duty, rd, stops, resume) < 0) return NULL;
    return Py_BuildValue("(ddddiLiLL)", st.v[0], st.v[1], st.travel[0], st.travel[1],
                         st.pin[0], st.count[0], st.pin[1], st.count[1], st.step_index);
}

/* set_sensing(position_fn, optics, boxes, positions, moments, cells_x, cells_y, constants,
 *             mount_x_m, mount_y_m, cell_m, reach_cells): what step reads the sensors with.
 * position_fn: cpBodyGetPosition's address; optics: an Optics with its reading set
 * (set_reading); positions, moments: the magnetometer's dipoles (3N float64, x y z each), cells_x,
 * cells_y: their cells (N int64); constants: magnetometer_reading's 18; the sensor's mount
 * on the robot; the dipoles within reach_cells cells of the sensor's count. */
static PyObject *Period_set_sensing(PeriodObject *self, PyObject *const *args,
                                    Py_ssize_t nargs) {
    if (nargs != 12) {
        PyErr_SetString(PyExc_TypeError,
                        "set_sensing(position_fn, optics, boxes, positions, moments, cells_x, "
                        "cells_y, constants, mount_x_m, mount_y_m, cell_m, reach_cells)");
        return NULL;
    }
    int failed = 0;
    void *position = pointer_arg(args[0], &failed);
    if (failed) return NULL;
    if (!PyObject_TypeCheck(args[1], &OpticsType) || !PyObject_TypeCheck(args[2], &BoxesType)) {
        PyErr_SetString(PyExc_TypeError, "set_sensing: optics must be an Optics, boxes Boxes");
        return NULL;
    }
    if (!((OpticsObject *)args[1])->has_reading) {
        PyErr_SetString(PyExc_ValueError, "set_sensing: the optics' set_reading must come first");
        return NULL;
    }
    PyObject *fast = PySequence_Fast(args[7], "constants must be a sequence of numbers");
    if (!fast) return NULL;
    if (PySequence_Fast_GET_SIZE(fast) != 18) {
        Py_DECREF(fast);
        PyErr_SetString(PyExc_ValueError, "constants must be 18 numbers");
        return NULL;
    }
    double k[18];
    for (int i = 0; i < 18; i++) k[i] = arg(PySequence_Fast_ITEMS(fast), i, &failed);
    Py_DECREF(fast);
    double mount_x = arg(args, 8, &failed), mount_y = arg(args, 9, &failed);
    double cell_m = arg(args, 10, &failed), reach = arg(args, 11, &failed);
    if (failed) return NULL;
    Py_ssize_t n = buffer_length(args[5]); /* the dipoles' cells_x */
    if (n < 0) return NULL;
    period_free_sensing(self);
    size_t bytes3 = (size_t)(n ? n : 1) * 3 * sizeof(double);
    size_t bytes1 = (size_t)(n ? n : 1) * sizeof(long long);
    self->dipole_pos = PyMem_Malloc(bytes3);
    self->dipole_mom = PyMem_Malloc(bytes3);
    self->near_pos = PyMem_Malloc(bytes3);
    self->near_mom = PyMem_Malloc(bytes3);
    self->dipole_cx = PyMem_Malloc(bytes1);
    self->dipole_cy = PyMem_Malloc(bytes1);
    if (!self->dipole_pos || !self->dipole_mom || !self->near_pos || !self->near_mom ||
        !self->dipole_cx || !self->dipole_cy) {
        period_free_sensing(self);
        PyErr_NoMemory();
        return NULL;
    }
    if (n && (read_buffer(args[3], "positions", 'd', 3 * n, self->dipole_pos) < 0 ||
              read_buffer(args[4], "moments", 'd', 3 * n, self->dipole_mom) < 0 ||
              read_buffer(args[5], "cells_x", 'q', n, self->dipole_cx) < 0 ||
              read_buffer(args[6], "cells_y", 'q', n, self->dipole_cy) < 0)) {
        period_free_sensing(self);
        return NULL;
    }
    self->n_dipoles = n;
    self->get_position = (body_get_vect_fn)(uintptr_t)position;
    Py_INCREF(args[1]);
    self->optics = (OpticsObject *)args[1];
    Py_INCREF(args[2]);
    self->boxes = (BoxesObject *)args[2];
    memcpy(self->mag, k, sizeof k);
    self->mount_x = mount_x;
    self->mount_y = mount_y;
    self->cell_m = cell_m;
    self->reach_cells = (long long)reach;
    self->has_sensing = 1;
    Py_RETURN_NONE;
}

static int period_advance(PeriodObject *self, PeriodState *st, const long duty[2],
                          const long rd[2], const long long stops[3], double resume);

/* What period_sense reads: the pose (theta in [-pi, pi]), the four discharge times, the
 * magnetometer's field and the reflectance read's duration (us). */
typedef struct {
    double x, y, theta;
    long td[4];
    double field[3], read_time;
} Sensed;

static void period_sense(PeriodObject *self, const double z[8], const double u[4],
                         const double zm[3], Sensed *r);

/* out (a new tuple of n) holding items, each a new reference or NULL (an error): out, or
 * NULL with out and the items released */
static PyObject *filled_tuple(PyObject *out, PyObject **items, Py_ssize_t n) {
    int failed = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        if (!items[i]) failed = 1;
        PyTuple_SET_ITEM(out, i, items[i] ? items[i] : Py_NewRef(Py_None));
    }
    if (failed) {
        Py_DECREF(out);
        return NULL;
    }
    return out;
}

/* The sensors at the end of a period, at the body's pose: the reflective sensors (read_on,
 * z its 8 and u its 4 draws) and the magnetometer (zm its 3 draws). */
static void period_sense(PeriodObject *self, const double z[8], const double u[4],
                         const double zm[3], Sensed *r) {
    /* RobotBody.pose */
    cpVect at = self->get_position(self->body);
    double theta = remainder(self->cp.get_angle(self->body), 2 * M_PI);
    r->x = at.x;
    r->y = at.y;
    r->theta = theta;
    r->read_time = read_on(self->optics, self->boxes, at.x, at.y, theta, z, u, r->td);
    /* Magnetometer.read: the dipoles within reach of the sensor's cell, in their order
     * (gathered again when the sensor enters another cell) */
    double c = cos(theta), s = sin(theta);
    double sx = at.x + self->mount_x * c - self->mount_y * s;
    double sy = at.y + self->mount_x * s + self->mount_y * c;
    long long cx = (long long)floor(sx / self->cell_m), cy = (long long)floor(sy / self->cell_m);
    if (self->near_n < 0 || cx != self->near_cx || cy != self->near_cy) { /* a new cell */
        Py_ssize_t m = 0;
        for (Py_ssize_t j = 0; j < self->n_dipoles; j++) {
            if (llabs(self->dipole_cx[j] - cx) > self->reach_cells ||
                llabs(self->dipole_cy[j] - cy) > self->reach_cells)
                continue;
            memcpy(self->near_pos + 3 * m, self->dipole_pos + 3 * j, 3 * sizeof(double));
            memcpy(self->near_mom + 3 * m, self->dipole_mom + 3 * j, 3 * sizeof(double));
            m++;
        }
        self->near_cx = cx;
        self->near_cy = cy;
        self->near_n = m;
    }
    Py_ssize_t m = self->near_n;
    magnetometer_core(self->mag, self->near_pos, self->near_mom, m, sx, sy, c, s, zm, r->field);
}

/* sim/motors.py check_command on a command's arguments given as ints (a bool or a numpy
 * integer by its value; anything else is left to the conversions, which refuse it): a
 * duty 0..DUTY_MAX, a direction 0 or 1, a pulse limit a count or NO_LIMIT; ValueError
 * naming the bad value, as it words it. */
static int period_check_command(PyObject *const *args) {
    static const char *names[7] = {"duty_left",    "duty_right",    "dir_left",   "dir_right",
                                   "stop_left_at", "stop_right_at", "stop_sum_at"};
    for (int i = 0; i < 7; i++) {
        /* an int, or what stands for one (a bool, a numpy integer): its value */
        PyObject *value = NULL;
        if (PyLong_CheckExact(args[i]))
            value = Py_NewRef(args[i]);
        else if (PyIndex_Check(args[i]) && !(value = PyNumber_Index(args[i])))
            return -1;
        if (!value) continue;
        int overflow = 0; /* past long long: +1 or -1, its sign */
        long long v = PyLong_AsLongLongAndOverflow(value, &overflow);
        Py_DECREF(value);
        if (v == -1 && PyErr_Occurred()) return -1;
        if (i < 2 && (overflow || v < 0 || v > DUTY_MAX)) {
            PyErr_Format(PyExc_ValueError, "%s %S is outside 0..%d", names[i], args[i],
                         DUTY_MAX);
            return -1;
        }
        if ((i == 2 || i == 3) && (overflow || (v != 0 && v != 1))) {
            PyErr_Format(PyExc_ValueError, "%s %S is not 0 or 1", names[i], args[i]);
            return -1;
        }
        if (i >= 4 && (overflow < 0 || (!overflow && v < NO_LIMIT))) {
            PyErr_Format(PyExc_ValueError, "%s %S is neither a pulse count nor %d (none)",
                         names[i], args[i], NO_LIMIT);
            return -1;
        }
    }
    return 0;
}

/* set_random(bit_generator): the numpy bit generator step_frame draws from (the run's
 * Generator's: its state advances as the Generator's own draws advance it). */
static PyObject *Period_set_random(PeriodObject *self, PyObject *bit_generator) {
    PyObject *capsule = PyObject_GetAttrString(bit_generator, "capsule");
    if (!capsule) return NULL;
    bitgen_t *bitgen = PyCapsule_GetPointer(capsule, "BitGenerator");
    Py_DECREF(capsule);
    if (!bitgen) return NULL;
    Py_INCREF(bit_generator);
    Py_XSETREF(self->bit_generator, bit_generator);
    self->bitgen = bitgen;
    Py_RETURN_NONE;
}

/* The command's seven fields, as MotorCommand names them (interned at import) */
static PyObject *command_names[7];

/* Build the frozen dataclass cls from its field names and values, as its own __init__
 * sets them (new_frozen's core); steals nothing. */
static PyObject *make_frozen(PyTypeObject *cls, PyObject *names, PyObject *const *values) {
    PyObject *obj = cls->tp_alloc(cls, 0);
    if (!obj) return NULL;
    for (Py_ssize_t i = 0; i < PyTuple_GET_SIZE(names); i++) {
        if (PyObject_GenericSetAttr(obj, PyTuple_GET_ITEM(names, i), values[i]) < 0) {
            Py_DECREF(obj);
            return NULL;
        }
    }
    return obj;
}

/* set_frames(frame_type, frame_names, pose_type, camera_rate_hz, read_time_us): what
 * step_frame answers with (the SensorFrame dataclass and its six field names, the Pose
 * named tuple), the camera's frame rate and the magnetometer's read time. */
static PyObject *Period_set_frames(PeriodObject *self, PyObject *const *args,
                                   Py_ssize_t nargs) {
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, "set_frames(frame_type, frame_names, pose_type, "
                                         "camera_rate_hz, read_time_us)");
        return NULL;
    }
    if (!PyType_Check(args[0]) || ((PyTypeObject *)args[0])->tp_alloc == NULL ||
        !PyTuple_CheckExact(args[1]) || PyTuple_GET_SIZE(args[1]) != 6 ||
        !PyType_Check(args[2]) || !PyType_IsSubtype((PyTypeObject *)args[2], &PyTuple_Type)) {
        PyErr_SetString(PyExc_TypeError, "set_frames: frame_type a type, frame_names a tuple "
                                         "of its 6 fields, pose_type a tuple subclass");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < 6; i++) {
        if (!PyUnicode_Check(PyTuple_GET_ITEM(args[1], i))) {
            PyErr_SetString(PyExc_TypeError, "set_frames: frame_names must be strings");
            return NULL;
        }
    }
    int failed = 0;
    double rate = arg(args, 3, &failed), read_time = arg(args, 4, &failed);
    if (failed) return NULL;
    if (!(rate > 0 && isfinite(rate)) || !(read_time >= 0 && isfinite(read_time))) {
        PyErr_Format(PyExc_ValueError,
                     "set_frames: camera_rate_hz %R must be positive, read_time_us %R "
                     "at least 0",
                     args[3], args[4]);
        return NULL;
    }
    Py_XSETREF(self->frame_type, Py_NewRef(args[0]));
    Py_XSETREF(self->frame_names, Py_NewRef(args[1]));
    Py_XSETREF(self->pose_type, Py_NewRef(args[2]));
    self->camera_rate = rate;
    self->read_time_us = read_time;
    Py_RETURN_NONE;
}

/* step_frame(cmd) -> (frame, pose, camera_z or None): Simulator._step_compiled from the
 * state held here (state, step_index, resume_s, camera_frames), which it leaves where the
 * period ends. The command checked as check_command checks it (nothing drawn if it is
 * refused); then the draws, in Simulator._step_python's order: when a camera frame falls
 * due by the period's end (a frame at each multiple of 1 / camera_rate_hz, counted in
 * camera_frames), the camera's 3 normals (camera_z, else None); the reflectance's 8 normals
 * and 4 uniforms, the magnetometer's 3 normals (rng.standard_normal(3).tolist(),
 * rng.standard_normal(8), rng.random(4), rng.standard_normal(3)); the period (run), the
 * reflective sensors and the magnetometer at the pose it ends in (period_sense), the main
 * loop's polls resumed after the reads; the SensorFrame and the Pose (set_frames) made
 * here. The Generator's lock is not taken: a run's generator is its own thread's. */
static PyObject *Period_step_frame(PeriodObject *self, PyObject *cmd) {
    if (!self->has_sensing || !self->bitgen || !self->frame_type) {
        PyErr_SetString(PyExc_ValueError,
                        "step_frame: set_sensing, set_random and set_frames come first");
        return NULL;
    }
    PyObject *fields[7];
    for (int i = 0; i < 7; i++) {
        fields[i] = PyObject_GetAttr(cmd, command_names[i]);
        if (!fields[i]) {
            for (int j = 0; j < i; j++) Py_DECREF(fields[j]);
            return NULL;
        }
    }
    long duty[2], rd[2];
    long long stops[3];
    int failed = period_check_command(fields) < 0;
    if (!failed) {
        duty[0] = (long)long_arg(fields, 0, &failed);
        duty[1] = (long)long_arg(fields, 1, &failed);
        rd[0] = (long)long_arg(fields, 2, &failed);
        rd[1] = (long)long_arg(fields, 3, &failed);
        for (int i = 0; i < 3; i++) stops[i] = long_arg(fields, 4 + i, &failed);
    }
    for (int i = 0; i < 7; i++) Py_DECREF(fields[i]);
    if (failed) return NULL;
    PeriodState st = self->held;
    double t_s = (double)(st.step_index + self->substeps) * self->dt; /* the period's end */
    long long frames_due = (long long)floor(t_s * self->camera_rate + 1e-6) + 1;
    int camera_due = frames_due > self->camera_frames;
    double cz[3], z[8], u[4], zm[3];
    if (camera_due) random_standard_normal_fill(self->bitgen, 3, cz);
    random_standard_normal_fill(self->bitgen, 8, z);
    random_standard_uniform_fill(self->bitgen, 4, u);
    random_standard_normal_fill(self->bitgen, 3, zm);
    if (period_advance(self, &st, duty, rd, stops, self->held_resume) < 0) return NULL;
    Sensed r;
    period_sense(self, z, u, zm, &r);
    self->held = st;
    self->held_resume = t_s + (r.read_time + self->read_time_us) * 1e-6;
    if (camera_due) self->camera_frames = frames_due;
    /* the frame: SensorFrame(t_s, td_us, mag_uT, enc_left, enc_right, None) */
    PyObject *td = PyTuple_New(4), *mag = PyTuple_New(3);
    if (td) {
        PyObject *items[4] = {PyLong_FromLong(r.td[0]), PyLong_FromLong(r.td[1]),
                              PyLong_FromLong(r.td[2]), PyLong_FromLong(r.td[3])};
        td = filled_tuple(td, items, 4);
    }
    if (mag) {
        PyObject *items[3] = {PyFloat_FromDouble(r.field[0]), PyFloat_FromDouble(r.field[1]),
                              PyFloat_FromDouble(r.field[2])};
        mag = filled_tuple(mag, items, 3);
    }
    PyObject *values[6] = {PyFloat_FromDouble(t_s), td, mag, PyLong_FromLongLong(st.count[0]),
                           PyLong_FromLongLong(st.count[1]), Py_NewRef(Py_None)};
    PyObject *frame = NULL, *pose = NULL, *camera = NULL;
    if (values[0] && td && mag && values[3] && values[4])
        frame = make_frozen((PyTypeObject *)self->frame_type, self->frame_names, values);
    for (int i = 0; i < 6; i++) Py_XDECREF(values[i]);
    PyTypeObject *pose_type = (PyTypeObject *)self->pose_type;
    pose = frame ? pose_type->tp_alloc(pose_type, 3) : NULL;
    if (pose) {
        PyObject *items[3] = {PyFloat_FromDouble(r.x), PyFloat_FromDouble(r.y),
                              PyFloat_FromDouble(r.theta)};
        pose = filled_tuple(pose, items, 3);
    }
    if (pose)
        camera = camera_due ? Py_BuildValue("(ddd)", cz[0], cz[1], cz[2]) : Py_NewRef(Py_None);
    PyObject *out = camera ? PyTuple_Pack(3, frame, pose, camera) : NULL;
    Py_XDECREF(frame);
    Py_XDECREF(pose);
    Py_XDECREF(camera);
    return out;
}

/* The held state, read and set (step_frame's) */
static PyObject *Period_get_state(PeriodObject *self, void *closure) {
    (void)closure;
    PeriodState *h = &self->held;
    return Py_BuildValue("(ddddiLiL)", h->v[0], h->v[1], h->travel[0], h->travel[1], h->pin[0],
                         h->count[0], h->pin[1], h->count[1]);
}

static int Period_set_state(PeriodObject *self, PyObject *value, void *closure) {
    (void)closure;
    if (!value) {
        PyErr_SetString(PyExc_TypeError, "Period.state cannot be deleted");
        return -1;
    }
    PyObject *fast = PySequence_Fast(value, "state must be a sequence of 8 numbers");
    if (!fast) return -1;
    if (PySequence_Fast_GET_SIZE(fast) != 8) {
        Py_DECREF(fast);
        PyErr_SetString(PyExc_ValueError, "state must hold 8 numbers (v_left, v_right, "
                                          "travel_left, travel_right, pin_left, count_left, "
                                          "pin_right, count_right)");
        return -1;
    }
    PyObject **items = PySequence_Fast_ITEMS(fast);
    int failed = 0;
    PeriodState h = self->held;
    h.v[0] = arg(items, 0, &failed);
    h.v[1] = arg(items, 1, &failed);
    h.travel[0] = arg(items, 2, &failed);
    h.travel[1] = arg(items, 3, &failed);
    h.pin[0] = (int)long_arg(items, 4, &failed);
    h.count[0] = long_arg(items, 5, &failed);
    h.pin[1] = (int)long_arg(items, 6, &failed);
    h.count[1] = long_arg(items, 7, &failed);
    Py_DECREF(fast);
    if (failed) return -1;
    self->held = h;
    return 0;
}

static PyGetSetDef Period_getset[] = {
    {"state", (getter)Period_get_state, (setter)Period_set_state,
     "(v_left, v_right, travel_left, travel_right, pin_left, count_left, pin_right, "
     "count_right): the held state step_frame steps from", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyMemberDef Period_members[] = {
    {"step_index", T_LONGLONG, offsetof(PeriodObject, held.step_index), 0,
     "physics steps since reset (held)"},
    {"resume_s", T_DOUBLE, offsetof(PeriodObject, held_resume), 0,
     "when the main loop came back from the last sensor read, s (held)"},
    {"camera_frames", T_LONGLONG, offsetof(PeriodObject, camera_frames), 0,
     "camera frames taken since reset (held)"},
    {NULL, 0, 0, 0, NULL},
};

static PyMethodDef Period_methods[] = {
    {"set_frames", (PyCFunction)(void (*)(void))Period_set_frames, METH_FASTCALL,
     "set_frames(frame_type, frame_names, pose_type, camera_rate_hz, read_time_us)"},
    {"step_frame", (PyCFunction)Period_step_frame, METH_O,
     "step_frame(cmd) -> (frame, pose, camera_z or None), from and to the held state"},
    {"set_sensing", (PyCFunction)(void (*)(void))Period_set_sensing, METH_FASTCALL,
     "set_sensing(position_fn, optics, boxes, positions, moments, cells_x, cells_y, "
     "constants, mount_x_m, mount_y_m, cell_m, reach_cells)"},
    {"set_random", (PyCFunction)Period_set_random, METH_O,
     "set_random(bit_generator): the numpy bit generator step_frame draws from"},
    {"run", (PyCFunction)(void (*)(void))Period_run, METH_FASTCALL,
     "run(duty_left, duty_right, dir_left, dir_right, stop_left_at, stop_right_at, "
     "stop_sum_at, v_left, v_right, travel_left, travel_right, pin_left, count_left, "
     "pin_right, count_right, step_index, resume_s) -> (v_left, v_right, travel_left, "
     "travel_right, pin_left, count_left, pin_right, count_right, step_index)"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject PeriodType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "mazebot_lab.sim._kernels.Period",
    .tp_basicsize = sizeof(PeriodObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "One control period of the simulator's motors, physics and encoders.",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Period_init,
    .tp_dealloc = (destructor)Period_dealloc,
    .tp_methods = Period_methods,
    .tp_getset = Period_getset,
    .tp_members = Period_members,
};


/* ---------------------------------------------------------------- the log's JSON messages */

typedef struct {
    char *data;
    Py_ssize_t len, cap;
    char local[1024];
} Text;

static int text_add(Text *t, const char *s, Py_ssize_t n) {
    if (t->len + n > t->cap) {
        Py_ssize_t cap = t->cap * 2;
        while (cap < t->len + n) cap *= 2;
        char *grown;
        if (t->data == t->local) {
            grown = PyMem_Malloc((size_t)cap);
            if (grown) memcpy(grown, t->local, (size_t)t->len);
        } else {
            grown = PyMem_Realloc(t->data, (size_t)cap);
        }
        if (!grown) {
            PyErr_NoMemory();
            return -1;
        }
        t->data = grown;
        t->cap = cap;
    }
    memcpy(t->data + t->len, s, (size_t)n);
    t->len += n;
    return 0;
}

static int text_add_str(Text *t, PyObject *str) { /* a str; NULL (an error) passes through */
    if (!str) return -1;
    Py_ssize_t n;
    const char *s = PyUnicode_AsUTF8AndSize(str, &n);
    int r = s ? text_add(t, s, n) : -1;
    Py_DECREF(str);
    return r;
}

/* a str as escape (json.encoder.encode_basestring_ascii) writes it: one of printable
 * ASCII but for '"' and '\\' between quotes as it is (every key and most values), any
 * other through escape itself */
static int json_str(Text *t, PyObject *s, PyObject *escape) {
#if PY_VERSION_HEX < 0x030C0000 /* a str is always ready from 3.12 on */
    if (PyUnicode_READY(s) != 0) return -1;
#endif
    if (PyUnicode_IS_ASCII(s)) {
        Py_ssize_t n = PyUnicode_GET_LENGTH(s), i = 0;
        const Py_UCS1 *c = PyUnicode_1BYTE_DATA(s);
        while (i < n && c[i] >= 0x20 && c[i] <= 0x7e && c[i] != '"' && c[i] != '\\') i++;
        if (i == n) {
            int r = text_add(t, "\"", 1);
            if (r == 0) r = text_add(t, (const char *)c, n);
            return r == 0 ? text_add(t, "\"", 1) : -1;
        }
    }
    return text_add_str(t, PyObject_CallOneArg(escape, s));
}

/* one value as json.JSONEncoder(separators=(",", ":")) writes it; what it does not know
 * (dicts, numpy scalars, ...) goes to fallback, the encoder's own encode */
static int json_value(Text *t, PyObject *v, PyObject *escape, PyObject *fallback, int depth) {
    if (v == Py_None) return text_add(t, "null", 4);
    if (v == Py_True) return text_add(t, "true", 4);
    if (v == Py_False) return text_add(t, "false", 5);
    if (PyFloat_Check(v)) {
        double d = PyFloat_AS_DOUBLE(v);
        if (d != d) return text_add(t, "NaN", 3);
        if (isinf(d)) return d > 0 ? text_add(t, "Infinity", 8) : text_add(t, "-Infinity", 9);
        /* float.__repr__'s own conversion, without its str; the last one's text kept, as
         * a tick's messages all begin with its time (the text depends on the bits alone) */
        static uint64_t last_bits = 0x7ff8dead00000000ULL; /* a NaN: never looked up */
        static char last_text[32];
        static Py_ssize_t last_len = 0;
        uint64_t bits;
        memcpy(&bits, &d, sizeof bits);
        if (bits != last_bits) {
            char *r = PyOS_double_to_string(d, 'r', 0, Py_DTSF_ADD_DOT_0, NULL);
            if (!r) return -1;
            size_t n = strlen(r);
            if (n >= sizeof last_text) {
                int ok = text_add(t, r, (Py_ssize_t)n);
                PyMem_Free(r);
                return ok;
            }
            memcpy(last_text, r, n);
            PyMem_Free(r);
            last_bits = bits;
            last_len = (Py_ssize_t)n;
        }
        return text_add(t, last_text, last_len);
    }
    if (PyLong_CheckExact(v)) {
        int overflow = 0;
        long long x = PyLong_AsLongLongAndOverflow(v, &overflow);
        if (!overflow) { /* the digits from the last, as int.__repr__ writes them */
            char digits[24], *end = digits + sizeof digits, *p = end;
            unsigned long long u = x < 0 ? 0ULL - (unsigned long long)x : (unsigned long long)x;
            do {
                *--p = (char)('0' + u % 10);
                u /= 10;
            } while (u);
            if (x < 0) *--p = '-';
            return text_add(t, p, end - p);
        }
        if (PyErr_Occurred()) return -1;
    }
    if (PyLong_Check(v)) return text_add_str(t, PyLong_Type.tp_repr(v));
    if (PyUnicode_Check(v)) return json_str(t, v, escape);
    if (PyDict_CheckExact(v) && depth < 8) {
        /* the encoder's {"key":value,...} in the dict's order, when every key is a str
         * (it writes other keys its own way: the fallback does) */
        PyObject *key, *item;
        Py_ssize_t pos = 0;
        while (PyDict_Next(v, &pos, &key, &item))
            if (!PyUnicode_Check(key)) return text_add_str(t, PyObject_CallOneArg(fallback, v));
        int r = text_add(t, "{", 1);
        pos = 0;
        for (Py_ssize_t i = 0; r == 0 && PyDict_Next(v, &pos, &key, &item); i++) {
            if (i) r = text_add(t, ",", 1);
            if (r == 0) r = json_str(t, key, escape);
            if (r == 0) r = text_add(t, ":", 1);
            if (r == 0) r = json_value(t, item, escape, fallback, depth + 1);
        }
        return r == 0 ? text_add(t, "}", 1) : -1;
    }
    if ((PyList_Check(v) || PyTuple_Check(v)) && depth < 8) {
        PyObject *fast = PySequence_Fast(v, "a list");
        if (!fast) return -1;
        Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
        int r = text_add(t, "[", 1);
        for (Py_ssize_t i = 0; i < n && r == 0; i++) {
            if (i) r = text_add(t, ",", 1);
            if (r == 0) r = json_value(t, PySequence_Fast_GET_ITEM(fast, i), escape, fallback,
                                       depth + 1);
        }
        Py_DECREF(fast);
        return r == 0 ? text_add(t, "]", 1) : -1;
    }
    return text_add_str(t, PyObject_CallOneArg(fallback, v));
}

/* The message {"k0":v0,...} as bytes, keys the pieces before each value ('{"k0":',
 * ',"k1":', ...), as logs/recorder.py's _JSON writes the dict. */
static PyObject *json_bytes(PyObject *keys, PyObject *values, PyObject *escape,
                            PyObject *fallback) {
    if (!PyTuple_Check(keys) || !PyTuple_Check(values) ||
        PyTuple_GET_SIZE(keys) != PyTuple_GET_SIZE(values)) {
        PyErr_SetString(PyExc_TypeError, "a message's keys and values: tuples of one length");
        return NULL;
    }
    Text t = {NULL, 0, (Py_ssize_t)sizeof t.local, {0}};
    t.data = t.local;
    int r = 0;
    for (Py_ssize_t i = 0; i < PyTuple_GET_SIZE(keys) && r == 0; i++) {
        PyObject *key = PyTuple_GET_ITEM(keys, i);
        Py_ssize_t n;
        const char *s = PyUnicode_Check(key) ? PyUnicode_AsUTF8AndSize(key, &n) : NULL;
        if (!s) {
            if (!PyErr_Occurred()) PyErr_SetString(PyExc_TypeError, "keys must be str");
            r = -1;
            break;
        }
        r = text_add(&t, s, n);
        if (r == 0) r = json_value(&t, PyTuple_GET_ITEM(values, i), escape, fallback, 0);
    }
    if (r == 0) r = text_add(&t, "}", 1);
    PyObject *out = r == 0 ? PyBytes_FromStringAndSize(t.data, t.len) : NULL;
    if (t.data != t.local) PyMem_Free(t.data);
    return out;
}

/* json_object(keys, values, escape, fallback) -> bytes: one message (escape:
 * json.encoder.encode_basestring_ascii; fallback: _JSON.encode). */
static PyObject *json_object(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    if (nargs != 4) {
        PyErr_SetString(PyExc_TypeError, "json_object(keys, values, escape, fallback)");
        return NULL;
    }
    return json_bytes(args[0], args[1], args[2], args[3]);
}

/* log_json(logs, keys, values, log_time_ns, escape, fallback) -> None: logs[i](message,
 * log_time_ns) for each message, in order: json_object(keys[i], values[i], ...), or
 * values[i] itself where keys[i] is None (bytes already encoded). A message that fails
 * stops the rest; those before it are logged. */
static PyObject *log_json(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    if (nargs != 6 || !PyTuple_Check(args[0]) || !PyTuple_Check(args[1]) ||
        !PyTuple_Check(args[2]) || PyTuple_GET_SIZE(args[1]) != PyTuple_GET_SIZE(args[0]) ||
        PyTuple_GET_SIZE(args[2]) != PyTuple_GET_SIZE(args[0])) {
        PyErr_SetString(PyExc_TypeError,
                        "log_json(logs, keys, values, log_time_ns, escape, fallback): logs, "
                        "keys and values tuples of one length");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < PyTuple_GET_SIZE(args[0]); i++) {
        PyObject *keys = PyTuple_GET_ITEM(args[1], i), *data;
        if (keys == Py_None) {
            data = PyTuple_GET_ITEM(args[2], i);
            Py_INCREF(data);
        } else {
            data = json_bytes(keys, PyTuple_GET_ITEM(args[2], i), args[4], args[5]);
            if (!data) return NULL;
        }
        PyObject *call[2] = {data, args[3]};
        PyObject *r = PyObject_Vectorcall(PyTuple_GET_ITEM(args[0], i), call, 2, NULL);
        Py_DECREF(data);
        if (!r) return NULL;
        Py_DECREF(r);
    }
    Py_RETURN_NONE;
}

/* ---------------------------------------------------------------- Foxglove's transform */

/* Protobuf as prost (foxglove-sdk) writes it: fields in number order, a scalar left out
 * when it is zero (or the empty string), a sub-message always written. */
typedef struct {
    uint8_t *p;
} Pb;

static void pb_varint(Pb *b, uint64_t v) {
    while (v >= 0x80) {
        *b->p++ = (uint8_t)(v | 0x80);
        v >>= 7;
    }
    *b->p++ = (uint8_t)v;
}

static void pb_double(Pb *b, int field, double d) {
    if (d == 0.0) return; /* and -0.0 */
    *b->p++ = (uint8_t)(field << 3 | 1);
    memcpy(b->p, &d, 8); /* little-endian (x86-64, AArch64) */
    b->p += 8;
}

static void pb_bytes(Pb *b, int field, const char *s, Py_ssize_t n) {
    if (n == 0) return;
    *b->p++ = (uint8_t)(field << 3 | 2);
    pb_varint(b, (uint64_t)n);
    memcpy(b->p, s, (size_t)n);
    b->p += n;
}

/* a sub-message of fewer than 128 bytes: its tag, its length, then what fill wrote */
static uint8_t *pb_open(Pb *b, int field) {
    *b->p++ = (uint8_t)(field << 3 | 2);
    return b->p++;
}

static void pb_close(Pb *b, uint8_t *length) { *length = (uint8_t)(b->p - length - 1); }

/* The check foxglove-sdk's classes make of a stamp: the time a u32 of seconds (1970 to
 * 2106); 0, or -1 with the error set (or an argument's conversion failed before). */
static int pb_time_ok(const char *what, long long ns) {
    if (PyErr_Occurred()) return -1;
    if (ns < 0 || ns / 1000000000 > UINT32_MAX) { /* foxglove.Timestamp's sec: a u32 */
        PyErr_Format(PyExc_OverflowError, "%s: log time %lld ns is not in 1970 to 2106", what,
                     ns);
        return -1;
    }
    return 0;
}

/* ... and of a stamped pose: the angle finite (math.sin's refusal), then the time. */
static int pb_stamped_pose_ok(const char *what, long long ns, double theta) {
    if (PyErr_Occurred()) return -1;
    if (isinf(theta)) {
        PyErr_SetString(PyExc_ValueError, "math domain error");
        return -1;
    }
    return pb_time_ok(what, ns);
}

/* google.protobuf.Timestamp (logs/scene.py's timestamp) */
static void pb_timestamp(Pb *b, int field, long long ns) {
    uint8_t *length = pb_open(b, field);
    if (ns / 1000000000) {
        *b->p++ = 1 << 3;
        pb_varint(b, (uint64_t)(ns / 1000000000));
    }
    if (ns % 1000000000) {
        *b->p++ = 2 << 3;
        pb_varint(b, (uint64_t)(ns % 1000000000));
    }
    pb_close(b, length);
}

/* foxglove.Vector3 (x, y, z) */
static void pb_xyz(Pb *b, int field, double x, double y, double z) {
    uint8_t *length = pb_open(b, field);
    pb_double(b, 1, x);
    pb_double(b, 2, y);
    pb_double(b, 3, z);
    pb_close(b, length);
}

/* foxglove.Vector3 (x, y, 0) */
static void pb_xy(Pb *b, int field, double x, double y) { pb_xyz(b, field, x, y, 0.0); }

/* foxglove.Quaternion of a rotation by theta about +z (logs/scene.py's yaw_quaternion) */
static void pb_yaw(Pb *b, int field, double theta) {
    uint8_t *length = pb_open(b, field);
    pb_double(b, 3, sin(theta / 2));
    pb_double(b, 4, cos(theta / 2));
    pb_close(b, length);
}

/* A frame name, up to 64 bytes; NULL with the error set. */
static const char *pb_frame_name(PyObject *name, Py_ssize_t *n, const char *usage) {
    const char *s = PyUnicode_AsUTF8AndSize(name, n);
    if (!s || *n > 64) {
        if (!PyErr_Occurred()) PyErr_SetString(PyExc_TypeError, usage);
        return NULL;
    }
    return s;
}

/* A stamped message's first arguments: nargs of them, the log time in ns, then two names
 * (up to 64 bytes each); 0, or -1 with the error set (usage, for a wrong count or name). */
static int pb_stamp_and_names(PyObject *const *args, Py_ssize_t nargs, Py_ssize_t want,
                              const char *usage, long long *ns, const char **a, Py_ssize_t *na,
                              const char **b, Py_ssize_t *nb) {
    if (nargs != want) {
        PyErr_SetString(PyExc_TypeError, usage);
        return -1;
    }
    *a = pb_frame_name(args[1], na, usage);
    *b = *a ? pb_frame_name(args[2], nb, usage) : NULL;
    if (!*b) return -1;
    *ns = PyLong_AsLongLong(args[0]);
    return 0;
}

/* frame_transform(log_time_ns, parent, child, x, y, theta) -> bytes: logs/scene.py's
 * frame_transform(...).encode(): foxglove.FrameTransform at that time, translation (x, y,
 * 0), rotation by theta about +z. */
static PyObject *frame_transform(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    static const char usage[] =
        "frame_transform(log_time_ns, parent, child, x, y, theta): frame names up to 64 bytes";
    Py_ssize_t n_parent = 0, n_child = 0;
    const char *parent, *child;
    long long ns;
    if (pb_stamp_and_names(args, nargs, 6, usage, &ns, &parent, &n_parent, &child, &n_child) < 0)
        return NULL;
    double x = PyFloat_AsDouble(args[3]), y = PyFloat_AsDouble(args[4]);
    double theta = PyFloat_AsDouble(args[5]);
    if (pb_stamped_pose_ok("frame_transform", ns, theta) < 0) return NULL;
    uint8_t out[256];
    Pb b = {out};
    pb_timestamp(&b, 1, ns);
    pb_bytes(&b, 2, parent, n_parent);
    pb_bytes(&b, 3, child, n_child);
    pb_xy(&b, 4, x, y);
    pb_yaw(&b, 5, theta);
    return PyBytes_FromStringAndSize((const char *)out, b.p - out);
}

/* pose_in_frame(log_time_ns, frame, x, y, theta) -> bytes: logs/scene.py's
 * pose_in_frame(...).encode(): foxglove.PoseInFrame at that time in that frame, at (x, y, 0)
 * turned by theta about +z. */
static PyObject *pose_in_frame(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    static const char usage[] =
        "pose_in_frame(log_time_ns, frame, x, y, theta): a frame name up to 64 bytes";
    Py_ssize_t n_frame = 0;
    if (nargs != 5) {
        PyErr_SetString(PyExc_TypeError, usage);
        return NULL;
    }
    const char *frame = pb_frame_name(args[1], &n_frame, usage);
    if (!frame) return NULL;
    long long ns = PyLong_AsLongLong(args[0]);
    double x = PyFloat_AsDouble(args[2]), y = PyFloat_AsDouble(args[3]);
    double theta = PyFloat_AsDouble(args[4]);
    if (pb_stamped_pose_ok("pose_in_frame", ns, theta) < 0) return NULL;
    uint8_t out[256];
    Pb b = {out};
    pb_timestamp(&b, 1, ns);
    pb_bytes(&b, 2, frame, n_frame);
    uint8_t *length = pb_open(&b, 3); /* foxglove.Pose */
    pb_xy(&b, 1, x, y);
    pb_yaw(&b, 2, theta);
    pb_close(&b, length);
    return PyBytes_FromStringAndSize((const char *)out, b.p - out);
}


/* the length of varint v */
static Py_ssize_t pb_varint_len(uint64_t v) {
    Py_ssize_t n = 1;
    while (v >= 0x80) {
        v >>= 7;
        n++;
    }
    return n;
}

/* line_strip_scene(log_time_ns, frame, entity_id, points, z, thickness, r, g, b, a) ->
 * bytes: logs/scene.py's trail_scene(points, log_time_ns, z).encode() for these points
 * ((x, y) pairs, at z 0 in the line's own frame): a foxglove.SceneUpdate of one entity (at
 * that time, in that frame, with no lifetime) holding one line strip of that thickness and
 * colour, its pose the frame's raised to z. */
static PyObject *line_strip_scene(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    static const char usage[] =
        "line_strip_scene(log_time_ns, frame, entity_id, points, z, thickness, r, g, b, a): "
        "names up to 64 bytes, points a list of (x, y)";
    Py_ssize_t n_frame = 0, n_id = 0;
    const char *frame, *entity_id;
    long long ns;
    if (pb_stamp_and_names(args, nargs, 10, usage, &ns, &frame, &n_frame, &entity_id, &n_id) < 0)
        return NULL;
    if (!PyList_Check(args[3])) {
        PyErr_SetString(PyExc_TypeError, usage);
        return NULL;
    }
    double z = PyFloat_AsDouble(args[4]), thickness = PyFloat_AsDouble(args[5]);
    double rgba[4];
    for (int i = 0; i < 4; i++) rgba[i] = PyFloat_AsDouble(args[6 + i]);
    if (pb_time_ok("line_strip_scene", ns) < 0) return NULL;

    /* the points, each a foxglove.Point3 (field 5 of LinePrimitive) at z 0 in the line's
     * own frame (its pose lifts it to z): at most 20 bytes */
    PyObject *points = args[3];
    Py_ssize_t n = PyList_GET_SIZE(points);
    uint8_t *point_bytes = PyMem_Malloc((size_t)(n * 20 + 1));
    if (!point_bytes) return PyErr_NoMemory();
    Pb b = {point_bytes};
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *xy = PyList_GET_ITEM(points, i);
        if (!PyTuple_Check(xy) || PyTuple_GET_SIZE(xy) != 2) {
            PyMem_Free(point_bytes);
            PyErr_SetString(PyExc_TypeError, usage);
            return NULL;
        }
        double x = PyFloat_AsDouble(PyTuple_GET_ITEM(xy, 0));
        double y = PyFloat_AsDouble(PyTuple_GET_ITEM(xy, 1));
        if (PyErr_Occurred()) {
            PyMem_Free(point_bytes);
            return NULL;
        }
        uint8_t *length = pb_open(&b, 5);
        pb_double(&b, 1, x);
        pb_double(&b, 2, y);
        pb_close(&b, length);
    }
    Py_ssize_t n_points = b.p - point_bytes;

    /* LinePrimitive: its pose (field 2, the frame's own raised to z) and thickness before the
     * points,
     * its colour (field 6) after; the type (a line strip, 0) left out as a zero */
    uint8_t head[64], tail[64];
    b.p = head;
    uint8_t *length = pb_open(&b, 2); /* foxglove.Pose */
    pb_xyz(&b, 1, 0.0, 0.0, z);
    pb_yaw(&b, 2, 0.0);
    pb_close(&b, length);
    pb_double(&b, 3, thickness);
    Py_ssize_t n_head = b.p - head;
    b.p = tail;
    length = pb_open(&b, 6); /* foxglove.Color */
    for (int i = 0; i < 4; i++) pb_double(&b, i + 1, rgba[i]);
    pb_close(&b, length);
    Py_ssize_t n_tail = b.p - tail;
    uint64_t n_line = (uint64_t)(n_head + n_points + n_tail);

    /* SceneEntity: timestamp, frame id, id, then the line (field 11) */
    uint8_t entity[192];
    b.p = entity;
    pb_timestamp(&b, 1, ns);
    pb_bytes(&b, 2, frame, n_frame);
    pb_bytes(&b, 3, entity_id, n_id);
    *b.p++ = 11 << 3 | 2;
    pb_varint(&b, n_line);
    Py_ssize_t n_entity_head = b.p - entity;
    uint64_t n_entity = (uint64_t)n_entity_head + n_line;

    /* SceneUpdate: the entity (field 2) */
    Py_ssize_t total = 1 + pb_varint_len(n_entity) + (Py_ssize_t)n_entity;
    PyObject *out = PyBytes_FromStringAndSize(NULL, total);
    if (!out) {
        PyMem_Free(point_bytes);
        return NULL;
    }
    b.p = (uint8_t *)PyBytes_AS_STRING(out);
    *b.p++ = 2 << 3 | 2;
    pb_varint(&b, n_entity);
    memcpy(b.p, entity, (size_t)n_entity_head);
    b.p += n_entity_head;
    memcpy(b.p, head, (size_t)n_head);
    b.p += n_head;
    memcpy(b.p, point_bytes, (size_t)n_points);
    b.p += n_points;
    memcpy(b.p, tail, (size_t)n_tail);
    PyMem_Free(point_bytes);
    return out;
}


/* ---------------------------------------------------------------- the link's frames */

/* link/codec.py cobs_encode over n bytes into out (room for n + n / 254 + 1): each run of
 * non-zero bytes after its length code, a run of 254 closed by the code 255; the length
 * written */
static Py_ssize_t cobs_stuff(const uint8_t *in, Py_ssize_t n, uint8_t *out) {
    uint8_t *o = out;
    Py_ssize_t i = 0;
    for (;;) {
        Py_ssize_t start = i;
        while (i < n && in[i] != 0) i++;
        const uint8_t *run = in + start;
        Py_ssize_t len = i - start;
        while (len >= 254) {
            *o++ = 255;
            memcpy(o, run, 254);
            o += 254;
            run += 254;
            len -= 254;
        }
        *o++ = (uint8_t)(len + 1);
        memcpy(o, run, (size_t)len);
        o += len;
        if (i >= n) break;
        i++; /* the zero the run ended at */
    }
    return o - out;
}

static PyObject *cobs_encode_c(PyObject *module, PyObject *data) {
    (void)module;
    Py_buffer view;
    if (PyObject_GetBuffer(data, &view, PyBUF_SIMPLE) < 0) return NULL;
    PyObject *out = PyBytes_FromStringAndSize(NULL, view.len + view.len / 254 + 1);
    if (out) {
        Py_ssize_t n = cobs_stuff(view.buf, view.len, (uint8_t *)PyBytes_AS_STRING(out));
        _PyBytes_Resize(&out, n);
    }
    PyBuffer_Release(&view);
    return out;
}

/* link/codec.py cobs_decode: the body of one frame's bytes (its 0x00 left off), or None
 * when its blocks do not end with it (bytes were lost) or a code is 0 (no frame holds
 * one: it ends the frame) */
static PyObject *cobs_decode_c(PyObject *module, PyObject *encoded) {
    (void)module;
    Py_buffer view;
    if (PyObject_GetBuffer(encoded, &view, PyBUF_SIMPLE) < 0) return NULL;
    const uint8_t *in = view.buf;
    Py_ssize_t n = view.len, i = 0;
    PyObject *out = PyBytes_FromStringAndSize(NULL, n); /* a body is never longer */
    if (!out) {
        PyBuffer_Release(&view);
        return NULL;
    }
    uint8_t *o = (uint8_t *)PyBytes_AS_STRING(out), *o0 = o;
    int bad = 0;
    while (i < n) {
        uint8_t code = in[i];
        Py_ssize_t end = i + code;
        if (code == 0 || end > n) {
            bad = 1;
            break;
        }
        memcpy(o, in + i + 1, (size_t)(code - 1));
        o += code - 1;
        i = end;
        if (i < n && code != 255) *o++ = 0;
    }
    PyBuffer_Release(&view);
    if (bad) {
        Py_DECREF(out);
        Py_RETURN_NONE;
    }
    _PyBytes_Resize(&out, o - o0);
    return out;
}

/* CRC-16/CCITT-FALSE (binascii.crc_hqx from 0xFFFF: polynomial 0x1021, no reflection) */
static uint16_t crc16_ccitt(const uint8_t *p, Py_ssize_t n, uint16_t crc) {
    for (Py_ssize_t i = 0; i < n; i++) {
        crc ^= (uint16_t)(p[i] << 8);
        for (int k = 0; k < 8; k++)
            crc = crc & 0x8000 ? (uint16_t)((crc << 1) ^ 0x1021) : (uint16_t)(crc << 1);
    }
    return crc;
}

/* link_frame(seq, kind, payload) -> bytes: link/codec.py encode's frame of a type and
 * payload: COBS over (LEN, SEQ, TYPE, payload, CRC-16 little-endian), then 0x00 */
static PyObject *link_frame(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "link_frame(seq, kind, payload)");
        return NULL;
    }
    long seq = PyLong_AsLong(args[0]), kind = PyLong_AsLong(args[1]);
    if ((seq == -1 || kind == -1) && PyErr_Occurred()) return NULL;
    if (seq < 0 || seq > 255 || kind < 0 || kind > 255) {
        PyErr_Format(PyExc_ValueError, "link_frame: seq %ld and kind %ld must be 0..255", seq,
                     kind);
        return NULL;
    }
    Py_buffer view;
    if (PyObject_GetBuffer(args[2], &view, PyBUF_SIMPLE) < 0) return NULL;
    if (view.len > 255) {
        PyBuffer_Release(&view);
        PyErr_Format(PyExc_ValueError, "link_frame: a payload of %zd bytes is over 255",
                     view.len);
        return NULL;
    }
    uint8_t body[3 + 255 + 2];
    Py_ssize_t n = 3 + view.len;
    body[0] = (uint8_t)view.len;
    body[1] = (uint8_t)seq;
    body[2] = (uint8_t)kind;
    memcpy(body + 3, view.buf, (size_t)view.len);
    PyBuffer_Release(&view);
    uint16_t crc = crc16_ccitt(body, n, 0xFFFF);
    body[n++] = (uint8_t)(crc & 0xFF);
    body[n++] = (uint8_t)(crc >> 8);
    uint8_t out[sizeof body + sizeof body / 254 + 2];
    Py_ssize_t m = cobs_stuff(body, n, out);
    out[m++] = 0;
    return PyBytes_FromStringAndSize((const char *)out, m);
}

/* ---------------------------------------------------------------- the link's range checks */

/* ints_within(values, lows, highs) -> bool: every value a plain int (not a bool, nor a
 * subclass) within its [low, high]; False says only that the caller's own checks must
 * look closer (link/messages.py Telemetry). */
static PyObject *ints_within(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    if (nargs != 3 || !PyTuple_Check(args[0]) || !PyTuple_Check(args[1]) ||
        !PyTuple_Check(args[2]) || PyTuple_GET_SIZE(args[1]) != PyTuple_GET_SIZE(args[0]) ||
        PyTuple_GET_SIZE(args[2]) != PyTuple_GET_SIZE(args[0])) {
        PyErr_SetString(PyExc_TypeError, "ints_within(values, lows, highs): tuples of one length");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < PyTuple_GET_SIZE(args[0]); i++) {
        PyObject *v = PyTuple_GET_ITEM(args[0], i);
        if (!PyLong_CheckExact(v)) Py_RETURN_FALSE;
        int overflow = 0;
        long long x = PyLong_AsLongLongAndOverflow(v, &overflow);
        if (overflow) Py_RETURN_FALSE;
        long long low = PyLong_AsLongLong(PyTuple_GET_ITEM(args[1], i));
        long long high = PyLong_AsLongLong(PyTuple_GET_ITEM(args[2], i));
        if (PyErr_Occurred()) return NULL;
        if (x < low || x > high) Py_RETURN_FALSE;
    }
    Py_RETURN_TRUE;
}

/* new_frozen(cls, names, *values) -> an instance of cls with each field of names set to its
 * value, as a frozen dataclass's own __init__ sets them (object.__setattr__, one field at a
 * time, in order): for a dataclass with no __post_init__, given every field, the object
 * cls(*values) makes. cls must be a type whose instances object.__setattr__ can set. */
static PyObject *new_frozen(PyObject *module, PyObject *const *args, Py_ssize_t nargs) {
    (void)module;
    if (nargs < 2 || !PyType_Check(args[0]) || !PyTuple_CheckExact(args[1]) ||
        PyTuple_GET_SIZE(args[1]) != nargs - 2) {
        PyErr_SetString(PyExc_TypeError,
                        "new_frozen(cls, names, *values): cls a type, names a tuple of as "
                        "many field names as values");
        return NULL;
    }
    PyTypeObject *cls = (PyTypeObject *)args[0];
    if (cls->tp_alloc == NULL || cls->tp_new == NULL) {
        PyErr_Format(PyExc_TypeError, "new_frozen: %s cannot be made", cls->tp_name);
        return NULL;
    }
    return make_frozen(cls, args[1], args + 2);
}

/* ---------------------------------------------------------------- the module */

static PyMethodDef module_methods[] = {
    {"new_frozen", (PyCFunction)(void (*)(void))new_frozen, METH_FASTCALL,
     "new_frozen(cls, names, *values) -> cls's instance, each field set as a frozen "
     "dataclass's __init__ sets it"},
    {"cobs_encode", (PyCFunction)cobs_encode_c, METH_O,
     "cobs_encode(data) -> bytes: link/codec.py cobs_encode"},
    {"cobs_decode", (PyCFunction)cobs_decode_c, METH_O,
     "cobs_decode(encoded) -> bytes or None: link/codec.py cobs_decode"},
    {"link_frame", (PyCFunction)(void (*)(void))link_frame, METH_FASTCALL,
     "link_frame(seq, kind, payload) -> bytes: link/codec.py encode's frame"},
    {"ints_within", (PyCFunction)(void (*)(void))ints_within, METH_FASTCALL,
     "ints_within(values, lows, highs) -> bool: every value a plain int in its range"},
    {"json_object", (PyCFunction)(void (*)(void))json_object, METH_FASTCALL,
     "json_object(keys, values, escape, fallback) -> bytes: one JSON object"},
    {"line_strip_scene", (PyCFunction)(void (*)(void))line_strip_scene, METH_FASTCALL,
     "line_strip_scene(log_time_ns, frame, entity_id, points, z, thickness, r, g, b, a) -> "
     "bytes: a foxglove.SceneUpdate of one line strip"},
    {"pose_in_frame", (PyCFunction)(void (*)(void))pose_in_frame, METH_FASTCALL,
     "pose_in_frame(log_time_ns, frame, x, y, theta) -> bytes: a foxglove.PoseInFrame"},
    {"log_json", (PyCFunction)(void (*)(void))log_json, METH_FASTCALL,
     "log_json(logs, keys, values, log_time_ns, escape, fallback) -> None: each message "
     "logged"},
    {"frame_transform", (PyCFunction)(void (*)(void))frame_transform, METH_FASTCALL,
     "frame_transform(log_time_ns, parent, child, x, y, theta) -> bytes: a "
     "foxglove.FrameTransform"},
    {"digitise", (PyCFunction)(void (*)(void))digitise, METH_FASTCALL,
     "digitise(4 td_us, 4 z, 4 phase_us, timeout_us, read_noise_us, resolution_us) -> 4 td_us"},
    {"dipole_field_uT", (PyCFunction)(void (*)(void))dipole_field_uT, METH_FASTCALL,
     "dipole_field_uT(positions, moments, x, y, z) -> (bx, by, bz), uT"},
    {"magnetometer_reading", (PyCFunction)(void (*)(void))magnetometer_reading, METH_FASTCALL,
     "magnetometer_reading(positions, moments, x, y, cos_t, sin_t, constants, z0, z1, z2) -> "
     "(x_uT, y_uT, z_uT)"},
    {"drive", (PyCFunction)(void (*)(void))drive, METH_FASTCALL,
     "drive(functions, space, body, control, left, right, dt_s, half_track_m, clock) -> "
     "(ground_left, ground_right)"},
    {"poll_encoder", (PyCFunction)(void (*)(void))poll_encoder, METH_FASTCALL,
     "poll_encoder(rim, dt_s, start_m, per_m, pin, count, t0_s, t1_s, poll_rate_hz, resume_s) "
     "-> (travel_m, pin, count)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT,
    .m_name = "_kernels",
    .m_doc = "The simulator's inner loops in C (see _kernels.c).",
    .m_size = -1,
    .m_methods = module_methods,
};

PyMODINIT_FUNC PyInit__kernels(void) {
    if (PyType_Ready(&BoxesType) < 0 || PyType_Ready(&OpticsType) < 0 ||
        PyType_Ready(&PeriodType) < 0)
        return NULL;
    static const char *command_fields[7] = {"duty_left",    "duty_right",    "dir_left",
                                            "dir_right",    "stop_left_at",  "stop_right_at",
                                            "stop_sum_at"};
    for (int i = 0; i < 7; i++) {
        command_names[i] = PyUnicode_InternFromString(command_fields[i]);
        if (!command_names[i]) return NULL;
    }
    PyObject *m = PyModule_Create(&module_def);
    if (!m) return NULL;
    Py_INCREF(&BoxesType);
    Py_INCREF(&OpticsType);
    Py_INCREF(&PeriodType);
    if (PyModule_AddObject(m, "Boxes", (PyObject *)&BoxesType) < 0 ||
        PyModule_AddObject(m, "Optics", (PyObject *)&OpticsType) < 0 ||
        PyModule_AddObject(m, "Period", (PyObject *)&PeriodType) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
