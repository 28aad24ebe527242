/* Known-bad "core" for the negative portability test: everything
 * check_symbols.cmake must reject (heap, printf, stdio, a global). Never part
 * of a product image. */
#include <stdio.h>
#include <stdlib.h>

int bad_core_counter; /* writable global */
int bad_core_run(int n);

int bad_core_run(int n)
{
    char *p = malloc((size_t)n + 1u);
    if (!p)
        return -1;
    printf("%d drones\n", n);
    FILE *f = fopen("theta.bin", "wb");
    if (f) {
        fwrite(p, 1, (size_t)n, f);
        fclose(f);
    }
    puts("done");
    free(p);
    return ++bad_core_counter;
}
