// An output folder written as one unit. Everything of a run goes into a fresh hidden sibling
// (".<name>.ilp-staging.<pid>.XXXXXX"), which replaces the folder only when every file is
// written (an atomic exchange of the two folders, where the file system has one). So a folder
// never mixes two runs: a failed or killed run leaves the previous folder as it was, and a
// staging folder left by a killed run is removed by the next run into the same place.
//
// A folder is only replaced when it is absent, empty, or carries the marker file a previous
// run left (kMarkerName, which lists that run's files) and holds nothing else; a folder holding
// any other file, or an input of this run, is refused, so a render never deletes a user's files.
#pragma once
#include <string>
#include <vector>

namespace ilp::core {

constexpr const char* kMarkerName = ".ilp-output";

// The refusals StagedFolder makes, without creating anything (a caller checks before its work).
void check_replaceable_folder(const std::string& dir, const std::vector<std::string>& protected_inputs);

class StagedFolder {
public:
    StagedFolder(const std::string& dir, const std::vector<std::string>& protected_inputs);
    ~StagedFolder();  // removes the staging folder unless commit() succeeded
    StagedFolder(const StagedFolder&) = delete;
    StagedFolder& operator=(const StagedFolder&) = delete;

    std::string staging_path(const std::string& name) const;  // where to write `name` now
    std::string final_path(const std::string& name) const;    // where it will be after commit()
    // Writes the marker (`run` says which run made the folder), then puts the folder in place.
    void commit(const std::string& run);

private:
    std::string given_;         // the folder as the caller spelled it (for messages and file lists)
    std::string dir_, staging_;  // absolute
    bool committed_ = false;
};

}  // namespace ilp::core
