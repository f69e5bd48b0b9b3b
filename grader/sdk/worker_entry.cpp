// rt-grade-worker-TREE: the grader's worker, linked with one tree (see worker.cpp).
int rtGradeWorkerMain(int argc, char** argv);

int main(int argc, char** argv) { return rtGradeWorkerMain(argc, argv); }
