/* PLACEHOLDER until covce lands. */
int main(void) { return 2; }
