// Hand-ins and activity logs in the class store (DATA_DIR/classes.db): tables `records` (one row
// per class: token hash, end, latest end, events not logged), `handins` (one JSON record per
// hand-in) and `activity` (one row per log line). ClassRecords (server/handins.cpp) keeps the
// working copy in memory and queues every change here; the store's thread writes them in order.
// At start every row is checked as hostile input: bad rows are deleted with a line in the log.
#include <sqlite3.h>

#include <algorithm>

#include "class_store.hpp"
#include "digest.hpp"
#include "class_code.hpp"
#include "sqlite_util.hpp"

namespace hooke::server {

namespace {

using sql::Stmt;




/// The largest hand-in record the server writes (answer 500 bytes, reason, names, hashes: a few
/// KiB); a stored one above this is refused.
constexpr long long max_handin_record_bytes = 16384;
/// A log line's fields: kind and student are short, detail is cut at 200 bytes (plus "...").
constexpr long long max_log_field_bytes = 1024;

}  // namespace

void ClassStore::records_open(const std::string& code, const std::string& token_hash, long long expires_ms) {
    queue_op([code, token_hash, expires_ms](sqlite3* db) {
        for (const char* del : {"DELETE FROM handins WHERE code = ?1", "DELETE FROM activity WHERE code = ?1"}) {
            Stmt d(db, del);
            d.text(1, code);
            sqlite3_step(d.s);
        }
        Stmt st(db, "INSERT OR REPLACE INTO records (code, token_hash, ended_ms, expires_ms, log_dropped) "
                    "VALUES (?1, ?2, NULL, ?3, 0)");
        st.text(1, code);
        st.text(2, token_hash);
        sqlite3_bind_int64(st.s, 3, expires_ms);
        sqlite3_step(st.s);
    });
}

void ClassStore::records_ended(const std::string& code, long long ended_ms) {
    queue_op([code, ended_ms](sqlite3* db) {
        Stmt st(db, "UPDATE records SET ended_ms = ?2 WHERE code = ?1 AND ended_ms IS NULL");
        st.text(1, code);
        sqlite3_bind_int64(st.s, 2, ended_ms);
        sqlite3_step(st.s);
    });
}

void ClassStore::records_handin(const std::string& code, long long id, std::string record_json) {
    queue_op([code, id, record = std::move(record_json)](sqlite3* db) {
        Stmt st(db, "INSERT OR REPLACE INTO handins (code, id, record) SELECT ?1, ?2, ?3 WHERE EXISTS "
                    "(SELECT 1 FROM records WHERE code = ?1)");
        st.text(1, code);
        sqlite3_bind_int64(st.s, 2, id);
        st.text(3, record);
        sqlite3_step(st.s);
    });
}

void ClassStore::records_log(const std::string& code, long long seq, long long time_ms, const std::string& kind,
                             const std::string& student, const std::string& detail) {
    queue_op([=](sqlite3* db) {
        Stmt st(db, "INSERT OR REPLACE INTO activity (code, seq, time_ms, kind, student, detail) "
                    "SELECT ?1, ?2, ?3, ?4, ?5, ?6 WHERE EXISTS (SELECT 1 FROM records WHERE code = ?1)");
        st.text(1, code);
        sqlite3_bind_int64(st.s, 2, seq);
        sqlite3_bind_int64(st.s, 3, time_ms);
        st.text(4, kind);
        st.text(5, student);
        st.text(6, detail);
        sqlite3_step(st.s);
    });
}

void ClassStore::records_dropped(const std::string& code, long long n) {
    {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        dropped_[code] = n;
    }
    cv_.notify_one();
}

void ClassStore::records_remove(const std::string& code) {
    {
        std::lock_guard<std::mutex> lock(queue_mutex_);
        dropped_.erase(code);
    }
    queue_op([code](sqlite3* db) {
        for (const char* del : {"DELETE FROM handins WHERE code = ?1", "DELETE FROM activity WHERE code = ?1",
                                "DELETE FROM records WHERE code = ?1"}) {
            Stmt d(db, del);
            d.text(1, code);
            sqlite3_step(d.s);
        }
    });
}

std::vector<StoredRecords> ClassStore::load_records(std::vector<std::string>& problems, std::size_t max_handins,
                                                    std::size_t max_log) {
    std::lock_guard<std::mutex> lock(db_mutex_);
    std::vector<StoredRecords> out;
    if (!db_) return out;
    std::vector<long long> bad_classes;  // rowids of `records`
    std::vector<std::pair<const char*, long long>> bad_rows;  // (table, rowid)
    {
        Stmt st(db_, "SELECT code, token_hash, ended_ms, expires_ms, log_dropped, typeof(code), typeof(token_hash), "
                     "typeof(ended_ms), typeof(expires_ms), typeof(log_dropped), rowid FROM records");
        while (sqlite3_step(st.s) == SQLITE_ROW) {
            StoredRecords r;
            r.code = sql::column_text(st.s, 0);
            std::string why;
            if (sql::column_text(st.s, 5) != "text" || !valid_class_code(r.code)) why = "the code is not 6 characters of the join-code alphabet";
            else if (sql::column_text(st.s, 6) != "text" || !is_sha256_hex(sql::column_text(st.s, 1))) why = "token_hash is not 64 hex digits";
            else if ((sql::column_text(st.s, 7) != "integer" && sql::column_text(st.s, 7) != "null") || sql::column_text(st.s, 8) != "integer" ||
                     sql::column_text(st.s, 9) != "integer")
                why = "ended_ms, expires_ms and log_dropped must be integers";
            if (!why.empty()) {
                problems.push_back("records of class \"" + printable_code(r.code) + "\" rejected and deleted: " + why);
                bad_classes.push_back(sqlite3_column_int64(st.s, 10));
                continue;
            }
            r.token_hash = sql::column_text(st.s, 1);
            r.ended_ms = sql::column_text(st.s, 7) == "null" ? -1 : sqlite3_column_int64(st.s, 2);
            r.expires_ms = sqlite3_column_int64(st.s, 3);
            r.log_dropped = std::max<long long>(0, sqlite3_column_int64(st.s, 4));
            out.push_back(std::move(r));
        }
    }
    for (StoredRecords& r : out) {
        const std::string who = "records of class " + r.code;
        {
            // Hand-ins in id order, at most max_handins; a record of the wrong type or size is dropped.
            Stmt st(db_, "SELECT id, record, typeof(id), typeof(record), length(CAST(record AS BLOB)), rowid FROM handins "
                         "WHERE code = ?1 ORDER BY id");
            st.text(1, r.code);
            std::size_t refused = 0, over = 0;
            while (sqlite3_step(st.s) == SQLITE_ROW) {
                if (sql::column_text(st.s, 2) != "integer" || sql::column_text(st.s, 3) != "text" ||
                    sqlite3_column_int64(st.s, 4) > max_handin_record_bytes) {
                    ++refused;
                    bad_rows.push_back({"DELETE FROM handins WHERE rowid = ?1", sqlite3_column_int64(st.s, 5)});
                    continue;
                }
                if (r.handins.size() >= max_handins) {
                    ++over;
                    continue;
                }
                r.handins.push_back({sqlite3_column_int64(st.s, 0), sql::column_text(st.s, 1)});
            }
            if (refused)
                problems.push_back(who + ": " + std::to_string(refused) + " hand-in rows are not an integer id with a JSON " +
                                   "text of at most " + std::to_string(max_handin_record_bytes) + " bytes; deleted");
            if (over)
                problems.push_back(who + ": " + std::to_string(over) + " hand-ins beyond --max-handins " +
                                   std::to_string(max_handins) + "; left out");
        }
        {
            Stmt st(db_, "SELECT seq, time_ms, kind, student, detail, typeof(seq), typeof(time_ms), typeof(kind), "
                         "typeof(student), typeof(detail), length(CAST(kind AS BLOB)) + length(CAST(student AS BLOB)) + "
                         "length(CAST(detail AS BLOB)), rowid FROM activity WHERE code = ?1 ORDER BY seq");
            st.text(1, r.code);
            std::size_t refused = 0, over = 0;
            while (sqlite3_step(st.s) == SQLITE_ROW) {
                if (sql::column_text(st.s, 5) != "integer" || sql::column_text(st.s, 6) != "integer" || sql::column_text(st.s, 7) != "text" ||
                    sql::column_text(st.s, 8) != "text" || sql::column_text(st.s, 9) != "text" ||
                    sqlite3_column_int64(st.s, 10) > max_log_field_bytes) {
                    ++refused;
                    bad_rows.push_back({"DELETE FROM activity WHERE rowid = ?1", sqlite3_column_int64(st.s, 11)});
                    continue;
                }
                if (r.log.size() >= max_log) {
                    ++over;
                    continue;
                }
                r.log.push_back({sqlite3_column_int64(st.s, 0), sqlite3_column_int64(st.s, 1), sql::column_text(st.s, 2),
                                 sql::column_text(st.s, 3), sql::column_text(st.s, 4)});
            }
            if (refused)
                problems.push_back(who + ": " + std::to_string(refused) + " activity rows of the wrong types or over " +
                                   std::to_string(max_log_field_bytes) + " bytes; deleted");
            if (over) problems.push_back(who + ": " + std::to_string(over) + " activity rows beyond the log's limit; left out");
        }
    }
    for (long long rowid : bad_classes) bad_rows.push_back({"DELETE FROM records WHERE rowid = ?1", rowid});
    for (const auto& [del, rowid] : bad_rows) {
        Stmt d(db_, del);
        sqlite3_bind_int64(d.s, 1, rowid);
        sqlite3_step(d.s);
    }
    // Rows of classes that have no records row (deleted above, or written by hand) go too.
    sql::exec(db_, "DELETE FROM handins WHERE code NOT IN (SELECT code FROM records)");
    sql::exec(db_, "DELETE FROM activity WHERE code NOT IN (SELECT code FROM records)");
    return out;
}

}  // namespace hooke::server
