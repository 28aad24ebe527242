/* covrun --pil I: drone I is the Cortex-M4F firmware under QEMU, behind
 * covbridge (its UART bridged to LCM). */
#include <stdio.h>
#include <string.h>

#include "covrun.h"

int covrun_pil_firmware(covrun *r)
{
    if (r->o.pil <= 0)
        return 0;
    if (!r->o.pil_fw) {
        snprintf(r->fwbuf, sizeof r->fwbuf, "%s/covpil-m4.elf", r->self);
        r->o.pil_fw = r->fwbuf;
    }
    if (!covrun_file_exists(r->o.pil_fw)) {
        fprintf(stderr, "covrun: --pil: no firmware %s (the host build makes it when "
                "arm-none-eabi-gcc is installed: scripts/setup.sh; or give --pil-firmware ELF)\n",
                r->o.pil_fw);
        return 2;
    }
    return 0;
}

void covrun_pil_report_path(covrun *r)
{
    snprintf(r->target_txt, sizeof r->target_txt, "%s/target.txt", r->o.out);
    for (int k = 1; r->o.resume && covrun_file_exists(r->target_txt) && k < 10000; k++)
        snprintf(r->target_txt, sizeof r->target_txt, "%s/target.%d.txt", r->o.out, k);
}

int covrun_pil_args(covrun *r, int id, char **argv, int k)
{
    if (id != r->o.pil)
        return k;
    argv[k++] = "--firmware";
    argv[k++] = r->o.pil_fw;
    argv[k++] = "--report";
    argv[k++] = r->target_txt;
    if (r->o.pil_corrupt) {
        argv[k++] = "--serial-corrupt";
        argv[k++] = r->o.pil_corrupt;
    }
    return k;
}

void covrun_pil_print_figures(const covrun *r)
{
    FILE *f = fopen(r->target_txt, "r");
    char line[512];
    if (f) {
        printf("target figures (%s):\n", r->target_txt);
        while (fgets(line, sizeof line, f))
            fputs(line, stdout);
        fclose(f);
    } else {
        fprintf(stderr, "covrun: warning: no target figures (%s)\n", r->target_txt);
    }
}
