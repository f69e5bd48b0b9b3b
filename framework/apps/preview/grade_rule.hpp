#pragma once
// How the preview grades the image on screen. In the kit: with the grader's own rubric
// (grader/rubric.json, read by rt::grading's loadRubric) and scoring (objectFraction and
// Rubric::imageScore, precisionScore on the precision scenes against the solution in double),
// the functions rt-grade scores a scene's image with. In a handout (no grader/, no rubric):
// with grading.json, the part of the rubric a student may see, written into the handout by
// grader/package/package.py (the pixel threshold, the image band, each public scene's points),
// on the same comparison (rt/compare.hpp).
#include <filesystem>
#include <memory>
#include <string>

#include "rt/image.hpp"

namespace rt::preview {

// An image graded against a truth, as the grader counts.
struct Grading {
    bool valid = false;
    long differing = 0, total = 0, foreground = 0;
    double share = 0;          // of the object pixels (a floor of 1% of the image), as the grader counts them
    std::string truth;         // "the solution", "the solution in double", "the reference image"
    bool graded = false;       // a grade could be given (see note where not)
    bool precision = false;    // scored as a precision scene (outline and shading against double)
    double outline = 0, floatOutline = 0;  // precision: the shares precisionScore compares
    double score = 0, bonus = 0, points = 0;
    std::string note;          // what was compared, where the grade is not the grader's or there is none
    bool full() const { return graded && score >= points - 1e-9; }
};

// In words, for the panel and the terminal: "spheres_and_triangles against the solution, as the
// grader counts: within tolerance, full marks: 4.00 of 4 (68 pixels differ, 0.099% of the object
// pixels)", or "... 900 pixels differ, 1.3% of the object pixels: grade 2.10 of 3".
std::string gradingLine(const std::string& scene, const Grading& grading);
// One line for scripts (--grade): "rt-preview grade: scene=NAME truth=solution differing=N
// object_pixels=M share=S graded=yes score=X points=P", the score to three decimals, as
// rt-grade's results.json rounds it.
std::string gradingRecord(const std::string& scene, const Grading& grading);

class GradeRule {
public:
    // The kit's grader/rubric.json where the kit has the grader, else the handout's grading.json
    // (sourceDir/grading.json); neither: no rule (the counts and grades are not available, and
    // why() says so). A file that is there but wrong throws std::runtime_error naming the file
    // and the field.
    static GradeRule load(const std::filesystem::path& sourceDir);

    GradeRule();
    ~GradeRule();
    GradeRule(GradeRule&&) noexcept;
    GradeRule& operator=(GradeRule&&) noexcept;

    bool available() const;
    const std::string& why() const { return why_; }   // why there is no rule
    const std::string& source() const { return source_; }  // the file the numbers come from
    bool kit() const;            // the grader's own rubric (not the handout's public part)
    float pixelThreshold() const;
    bool isStability(const std::string& scene) const;
    double points(const std::string& scene) const;

    // The image against the truth, counted and graded as rt-grade grades the scene. On a
    // precision scene, floatSolution and doubleTruth (the solution in float and in double) give
    // the grader's precision score where both are there; the count stays against `truth`.
    Grading grade(const std::string& scene, const Image& image, const Image& truth, const std::string& truthName,
                  Color background, const Image* floatSolution, const Image* doubleTruth) const;

private:
    struct Rules;
    std::unique_ptr<Rules> rules_;
    std::string why_, source_;
};

}  // namespace rt::preview
