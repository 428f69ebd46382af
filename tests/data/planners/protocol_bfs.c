/* A planner for planner=process in C: breadth-first search over the request's neighbour
 * lists. Build: cc -O2 -o protocol_bfs protocol_bfs.c; run: planner.command=./protocol_bfs
 *
 * The request is the JSON object {"width": W, "height": H, "start": v, "target": v,
 * "neighbours": [[v, ...], ...]}; this reads it with a small scanner that knows its shape. */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *read_all(FILE *in) {
    size_t size = 0, cap = 1 << 16;
    char *text = malloc(cap);
    size_t n;
    while (text && (n = fread(text + size, 1, cap - size - 1, in)) > 0) {
        size += n;
        if (size + 1 == cap) text = realloc(text, cap *= 2);
    }
    if (text) text[size] = '\0';
    return text;
}

/* The integer after "key": in text, or -1. */
static long field(const char *text, const char *key) {
    char quoted[32];
    snprintf(quoted, sizeof quoted, "\"%s\"", key);
    const char *at = strstr(text, quoted);
    if (!at) return -1;
    at = strchr(at, ':');
    return at ? strtol(at + 1, NULL, 10) : -1;
}

int main(void) {
    char *text = read_all(stdin);
    if (!text) return 1;
    long width = field(text, "width"), height = field(text, "height");
    long start = field(text, "start"), target = field(text, "target");
    long n = width * height;
    const char *at = strstr(text, "\"neighbours\"");
    if (n <= 0 || start < 0 || target < 0 || start >= n || target >= n || !at) {
        fprintf(stderr, "bad request\n");
        return 2;
    }
    /* Each vertex has at most 4 neighbours (N, E, S, W). */
    long *adj = malloc(sizeof(long) * 4 * n), *degree = calloc(n, sizeof(long));
    long *previous = malloc(sizeof(long) * n), *queue = malloc(sizeof(long) * n);
    at = strchr(at, '[') + 1; /* the outer list */
    for (long v = 0; v < n; v++) {
        at = strchr(at, '[') + 1; /* vertex v's list */
        while (*at != ']') {
            if (isdigit((unsigned char)*at)) {
                char *end;
                long u = strtol(at, &end, 10);
                if (u < n && degree[v] < 4) adj[4 * v + degree[v]++] = u;
                at = end;
            } else {
                at++;
            }
        }
    }
    for (long v = 0; v < n; v++) previous[v] = -2; /* -2: not reached */
    long head = 0, tail = 0;
    previous[start] = -1;
    queue[tail++] = start;
    while (head < tail && previous[target] == -2) {
        long v = queue[head++];
        for (long k = 0; k < degree[v]; k++) {
            long u = adj[4 * v + k];
            if (previous[u] == -2) {
                previous[u] = v;
                queue[tail++] = u;
            }
        }
    }
    long length = 0;
    for (long v = target; v >= 0 && previous[target] != -2; v = previous[v]) queue[length++] = v;
    printf("{\"path\": [");
    for (long k = length - 1; k >= 0; k--) printf(k ? "%ld, " : "%ld", queue[k]);
    printf("]}\n");
    return 0;
}
