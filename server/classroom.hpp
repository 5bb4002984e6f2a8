#pragma once
/// What the hub keeps per class beside its session: the roster, the mode ("follow" the teacher's
/// session, "explore" a private copy each, "show" one student's session to everyone), the
/// students' explore sessions and the table the teacher sees. Owned by the io thread.
#include <cstdint>
#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "classes.hpp"

namespace hooke::server {

struct Session;

struct ClassRoom {
    enum class Mode { follow, explore, show };
    std::string code;
    ClassRoster roster;
    std::uint64_t teacher = 0;                     ///< connection id of the teacher (0: none connected)
    Mode mode = Mode::follow;
    std::string shown;                             ///< Mode::show: whose session everyone watches
    std::map<std::string, Session*> explore;       ///< student name -> explore session
    std::map<std::string, std::uint64_t> online;   ///< connected student name -> connection id
    std::map<std::string, nlohmann::json> last_edit;  ///< student name -> their last edit (bounded)
    std::map<std::string, nlohmann::json> rows;    ///< student name -> last table row (a busy session keeps it)
    std::set<std::uint64_t> handin_clients;        ///< connections with a hand-in being checked
    double next_table_s = 0;                       ///< when the next `students` event is due [s]
    std::string saved_roster;                      ///< the roster the class store holds (JSON text)
};

inline const char* mode_name(ClassRoom::Mode m) {
    return m == ClassRoom::Mode::explore ? "explore" : m == ClassRoom::Mode::show ? "show" : "follow";
}

}  // namespace hooke::server
