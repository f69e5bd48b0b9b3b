// rt-render-TREE: the render command, linked with one tree.
int rtRenderMain(int argc, char** argv);

int main(int argc, char** argv) { return rtRenderMain(argc, argv); }
