/* Entry point of the known-bad image (negative portability test). */
int bad_core_run(int n);
int main(void);

int main(void)
{
    return bad_core_run(2);
}
