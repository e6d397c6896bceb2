/*
 * fastdds_controller: the lab's controller on eProsima Fast DDS (Debian's
 * libfastrtps-dev 2.9), from docs/protocol.md and the run list of
 * ives-sim --print-runs json, as docs/examples/external_controller.c is on
 * Cyclone DDS. Its types are generated at build time by fastddsgen from
 * idl/ives.idl, with the module's constants written out first
 * (inline_constants.cmake: fastddsgen 2.3 leaves them unqualified). It
 * joins an --insecure lockstep lab as its external controller
 * (tests/interop/test_fastdds_controller.sh). With IVES_PKI and
 * IVES_IDENTITY it takes that identity of the lab's PKI: the way to see
 * that Fast DDS 2.9 and Cyclone DDS 0.10 fail the DDS Security handshake
 * whenever Fast DDS requests it (docs/protocol.md, "Security").
 * The law: u = clamp(K x22, +-u_max) on the plant state delay_periods
 * controller periods old (zero before), stamped t + P for the state at t.
 * Units: SI, times in ns.
 *   ives-fastdds-controller RUNS.json DOMAIN RUN_ID
 */
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <cjson/cJSON.h>
#include <cstdlib>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ivesPubSubTypes.h"

using namespace eprosima::fastdds::dds;

namespace {

const int kServices = 6; /* road, srm, tire, controller, plant, recorder */
const char *const kServiceNames[kServices] = {"road", "srm", "tire", "controller", "plant", "recorder"};
const int kController = 3, kPlant = 4, kRecorder = 5;
const Duration_t kWait(0, 50000000);
const auto kTimeout = std::chrono::seconds(60);

int64_t now_ns()
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

bool fail(const std::string &what)
{
    std::fprintf(stderr, "fastdds_controller: %s\n", what.c_str());
    return false;
}

/* One run of the run list. */
struct Run {
    bool controlled = false;
    std::array<double, 9> k{};
    double u_max_n = 0;
    int delay_periods = 0;
    int64_t period_ns = 0, last_ns = -1;
};

bool load_runs(const char *path, uint64_t &hash, std::vector<Run> &runs)
{
    std::ifstream f(path);
    std::stringstream text;
    text << f.rdbuf();
    cJSON *root = cJSON_Parse(text.str().c_str());
    const cJSON *list = cJSON_GetObjectItem(root, "runs");
    const cJSON *h = cJSON_GetObjectItem(root, "scenario_hash");
    bool ok = cJSON_IsArray(list) && cJSON_IsString(h) && std::sscanf(h->valuestring, "%" SCNx64, &hash) == 1;
    for (int i = 0; ok && i < cJSON_GetArraySize(list); i++) {
        const cJSON *r = cJSON_GetArrayItem(list, i);
        const cJSON *control = cJSON_GetObjectItem(cJSON_GetObjectItem(r, "topics"), "ives_control");
        Run o;
        o.period_ns = (int64_t)cJSON_GetNumberValue(cJSON_GetObjectItem(control, "period_ns"));
        o.last_ns = (int64_t)cJSON_GetNumberValue(cJSON_GetObjectItem(control, "last_stamp_ns"));
        o.controlled = cJSON_GetNumberValue(cJSON_GetObjectItem(control, "samples")) > 0;
        if (o.controlled) {
            const cJSON *k = cJSON_GetObjectItem(r, "k");
            for (int j = 0; j < 9; j++)
                o.k[j] = cJSON_GetNumberValue(cJSON_GetArrayItem(k, j));
            o.u_max_n = cJSON_GetNumberValue(cJSON_GetObjectItem(r, "u_max_n"));
            o.delay_periods = (int)cJSON_GetNumberValue(cJSON_GetObjectItem(r, "delay_periods"));
            ok = cJSON_GetArraySize(k) == 9 && o.delay_periods >= 0 &&
                 !cJSON_IsTrue(cJSON_GetObjectItem(r, "gain_schedule"));
        }
        runs.push_back(o);
    }
    cJSON_Delete(root);
    return ok || fail(std::string(path) + ": not a run list this controller can follow");
}

class Controller {
public:
    Controller(std::string run_id, uint64_t hash) : run_id_(std::move(run_id)), hash_(hash)
    {
        for (int &s : peer_state_)
            s = -1;
    }
    ~Controller()
    {
        if (pp_) {
            pp_->delete_contained_entities();
            DomainParticipantFactory::get_instance()->delete_participant(pp_);
        }
    }

    /* The discovery of docs/protocol.md: UDP on the loopback only, no
     * multicast, unicast to 127.0.0.1 at participant indices 0 to 7. */
    bool open(int domain)
    {
        DomainParticipantQos pq;
        pq.transport().use_builtin_transports = false;
        auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
        udp->interfaceWhiteList.push_back("127.0.0.1");
        udp->maxInitialPeersRange = 8;
        pq.transport().user_transports.push_back(udp);
        eprosima::fastrtps::rtps::Locator_t peer;
        eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
        pq.wire_protocol().builtin.initialPeersList.push_back(peer);
        pq.wire_protocol().builtin.avoid_builtin_multicast = true;
        pq.wire_protocol().builtin.metatrafficMulticastLocatorList.clear();
        /* DDS Security, when IVES_PKI and IVES_IDENTITY name an identity of
         * the lab's PKI (deploy/ives-pki): Fast DDS's builtin plugins */
        const char *pki = std::getenv("IVES_PKI"), *who = std::getenv("IVES_IDENTITY");
        if (pki && who && *pki && *who) {
            const std::string dir = std::string("file://") + pki + "/";
            auto &props = pq.properties().properties();
            props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
            props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", dir + "ca.pem");
            props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", dir + who + ".pem");
            props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", dir + who + ".key");
            props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
            props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", dir + "ca.pem");
            props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", dir + "governance.p7s");
            props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions",
                               dir + who + ".permissions.p7s");
            props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
        }
        pp_ = DomainParticipantFactory::get_instance()->create_participant(domain, pq);
        if (!pp_)
            return fail("create_participant");
        PublisherQos pubq;
        pubq.partition().push_back(run_id_.c_str()); /* the run id is the one partition */
        SubscriberQos subq;
        subq.partition().push_back(run_id_.c_str());
        pub_ = pp_->create_publisher(pubq);
        sub_ = pp_->create_subscriber(subq);
        TypeSupport state_t(new ives::PlantStatePubSubType()), control_t(new ives::ControlPubSubType()),
            status_t(new ives::StatusPubSubType());
        if (!pub_ || !sub_ || state_t.register_type(pp_) != ReturnCode_t::RETCODE_OK ||
            control_t.register_type(pp_) != ReturnCode_t::RETCODE_OK ||
            status_t.register_type(pp_) != ReturnCode_t::RETCODE_OK)
            return fail("the publisher, subscriber or types");
        Topic *state = pp_->create_topic("ives_plant_state", state_t.get_type_name(), TOPIC_QOS_DEFAULT);
        Topic *control = pp_->create_topic("ives_control", control_t.get_type_name(), TOPIC_QOS_DEFAULT);
        Topic *status = pp_->create_topic("ives_status", status_t.get_type_name(), TOPIC_QOS_DEFAULT);
        if (!state || !control || !status)
            return fail("create_topic");
        state_reader_ = sub_->create_datareader(state, reader_qos(KEEP_ALL_HISTORY_QOS, VOLATILE_DURABILITY_QOS));
        control_writer_ = pub_->create_datawriter(control, writer_qos(KEEP_ALL_HISTORY_QOS, VOLATILE_DURABILITY_QOS));
        status_reader_ =
            sub_->create_datareader(status, reader_qos(KEEP_ALL_HISTORY_QOS, TRANSIENT_LOCAL_DURABILITY_QOS));
        status_writer_ =
            pub_->create_datawriter(status, writer_qos(KEEP_LAST_HISTORY_QOS, TRANSIENT_LOCAL_DURABILITY_QOS));
        return (state_reader_ && control_writer_ && status_reader_ && status_writer_) ||
               fail("the readers and writers");
    }

    /* The start handshake of docs/protocol.md. */
    bool handshake()
    {
        for (auto until = std::chrono::steady_clock::now() + kTimeout; std::chrono::steady_clock::now() < until;
             std::this_thread::sleep_for(std::chrono::milliseconds(10))) {
            PublicationMatchedStatus sw, cw;
            SubscriptionMatchedStatus pr;
            status_writer_->get_publication_matched_status(sw);
            control_writer_->get_publication_matched_status(cw);
            state_reader_->get_subscription_matched_status(pr);
            if (!poll_status())
                return false;
            /* 6 status readers, ours too; the plant and the recorder on
             * ives_control; the plant's writer on ives_plant_state */
            if (status_seq_ == 0 && sw.current_count >= kServices && cw.current_count >= 2 && pr.current_count >= 1 &&
                !put_status(ives::SERVICE_READY, 0))
                return false;
            bool ready = status_seq_ > 0;
            for (int s = 0; s < kServices; s++)
                ready = ready && (s == kController || peer_state_[s] == ives::SERVICE_READY ||
                                  peer_state_[s] == ives::SERVICE_DONE);
            if (ready)
                return true;
        }
        return fail("the handshake: no READY from every peer within 60 s");
    }

    /* One ass_dvas run: the sample stamped 0, then u(t + P) from x(t - tau). */
    bool control_run(uint32_t run, const Run &r)
    {
        std::vector<std::array<double, 9>> delayed(r.delay_periods + 1, std::array<double, 9>{});
        if (!put_control(run, 0, 0.0, 0.0, -1, -1))
            return false;
        for (int64_t t = 0, k = 0; t + r.period_ns <= r.last_ns; t += r.period_ns, k++) {
            std::array<double, 9> x;
            int64_t wall;
            if (!take_state(run, t, x, wall))
                return false;
            delayed[k % (r.delay_periods + 1)] = x;
            const std::array<double, 9> &xd = r.delay_periods == 0 ? x : delayed[(k + 1) % (r.delay_periods + 1)];
            double u_raw = 0.0;
            for (int i = 0; i < 9; i++)
                u_raw += r.k[i] * xd[i];
            double u = u_raw > r.u_max_n ? r.u_max_n : u_raw < -r.u_max_n ? -r.u_max_n : u_raw;
            if (!put_control(run, t + r.period_ns, u, u_raw, wall, t))
                return false;
        }
        return true;
    }

    /* DONE, every command acknowledged, then the plant's and the recorder's DONE. */
    bool finish(uint32_t last_run)
    {
        if (!put_status(ives::SERVICE_DONE, last_run))
            return false;
        control_writer_->wait_for_acknowledgments(Duration_t(60, 0));
        for (auto until = std::chrono::steady_clock::now() + kTimeout; std::chrono::steady_clock::now() < until;
             std::this_thread::sleep_for(std::chrono::milliseconds(10))) {
            if (!poll_status())
                return false;
            if (peer_state_[kPlant] == ives::SERVICE_DONE && peer_state_[kRecorder] == ives::SERVICE_DONE)
                return true;
        }
        return fail("the plant and the recorder did not end");
    }

private:
    static void common_qos(ReliabilityQosPolicy &rel, LivelinessQosPolicy &live, DataRepresentationQosPolicy &rep)
    {
        rel.kind = RELIABLE_RELIABILITY_QOS;
        rel.max_blocking_time = Duration_t(10, 0);
        live.kind = AUTOMATIC_LIVELINESS_QOS;
        live.lease_duration = Duration_t(1, 0);
        live.announcement_period = Duration_t(0, 500000000);
        rep.m_value.clear();
        rep.m_value.push_back(XCDR_DATA_REPRESENTATION); /* XCDR1 */
    }
    static DataWriterQos writer_qos(HistoryQosPolicyKind history, DurabilityQosPolicyKind durability)
    {
        DataWriterQos q = DATAWRITER_QOS_DEFAULT;
        common_qos(q.reliability(), q.liveliness(), q.representation());
        q.history().kind = history;
        q.history().depth = 1;
        q.durability().kind = durability;
        return q;
    }
    static DataReaderQos reader_qos(HistoryQosPolicyKind history, DurabilityQosPolicyKind durability)
    {
        DataReaderQos q = DATAREADER_QOS_DEFAULT;
        common_qos(q.reliability(), q.liveliness(), q.type_consistency().representation);
        q.history().kind = history;
        q.durability().kind = durability;
        return q;
    }

    bool put_status(ives::ServiceState state, uint32_t run_index)
    {
        ives::Status st;
        st.run_id(run_id_);
        st.service("controller");
        st.run_index(run_index);
        st.t_ns(0);
        st.seq(status_seq_++);   /* 0 READY, 1 DONE */
        st.scenario_hash(hash_); /* echoed, not recomputed */
        st.state(state);
        st.pid((int32_t)getpid());
        st.start_ns(0);
        st.culprit(-1);
        return status_writer_->write(&st) || fail("writing the status");
    }

    bool poll_status()
    {
        ives::Status st;
        SampleInfo info;
        while (status_reader_->take_next_sample(&st, &info) == ReturnCode_t::RETCODE_OK) {
            if (!info.valid_data || st.run_id().to_string() != run_id_)
                continue;
            for (int s = 0; s < kServices; s++)
                if (s != kController && st.service().to_string() == kServiceNames[s])
                    peer_state_[s] = (int)st.state();
        }
        for (int s = 0; s < kServices; s++)
            if (peer_state_[s] == ives::SERVICE_FAILED || peer_state_[s] == ives::SERVICE_STOPPED)
                return fail(std::string("stopping: the ") + kServiceNames[s] + " failed or stopped");
        return true;
    }

    /* The plant state of run `run` stamped t: older ones are dropped. */
    bool take_state(uint32_t run, int64_t t, std::array<double, 9> &x, int64_t &wall)
    {
        for (auto until = std::chrono::steady_clock::now() + kTimeout; std::chrono::steady_clock::now() < until;) {
            ives::PlantState ps;
            SampleInfo info;
            if (state_reader_->take_next_sample(&ps, &info) != ReturnCode_t::RETCODE_OK) {
                if (!poll_status())
                    return false;
                state_reader_->wait_for_unread_message(kWait);
                continue;
            }
            if (!info.valid_data || ps.run_id().to_string() != run_id_)
                continue;
            if (ps.scenario_hash() != hash_)
                return fail("a plant state of another scenario");
            if (ps.run_index() > run || (ps.run_index() == run && ps.t_ns() > t))
                return fail("a plant state was lost (a later one came)");
            if (ps.run_index() == run && ps.t_ns() == t) {
                x = ps.x22();
                wall = ps.wall_ns();
                for (double v : x)
                    if (!std::isfinite(v))
                        return fail("a plant state that is not finite");
                return true;
            }
        }
        return fail("no plant state within 60 s");
    }

    bool put_control(uint32_t run, int64_t t_ns, double u, double u_raw, int64_t state_wall_ns, int64_t state_t_ns)
    {
        ives::Control m;
        m.run_id(run_id_);
        m.run_index(run);
        m.t_ns(t_ns);
        m.seq(control_seq_++);
        m.scenario_hash(hash_);
        m.wall_ns(now_ns());
        m.u_n(u);
        m.u_raw_n(u_raw);
        m.tau_sched_ms(-1.0); /* a fixed gain */
        m.state_wall_ns(state_wall_ns);
        m.state_t_ns(state_t_ns);
        return control_writer_->write(&m) || fail("writing ives_control");
    }

    std::string run_id_;
    uint64_t hash_;
    uint64_t control_seq_ = 0, status_seq_ = 0;
    int peer_state_[kServices];
    DomainParticipant *pp_ = nullptr;
    Publisher *pub_ = nullptr;
    Subscriber *sub_ = nullptr;
    DataReader *state_reader_ = nullptr, *status_reader_ = nullptr;
    DataWriter *control_writer_ = nullptr, *status_writer_ = nullptr;
};

} // namespace

int main(int argc, char **argv)
{
    if (argc != 4) {
        std::fprintf(stderr, "usage: %s RUNS.json DOMAIN RUN_ID\n", argv[0]);
        return 2;
    }
    uint64_t hash = 0;
    std::vector<Run> runs;
    if (!load_runs(argv[1], hash, runs))
        return 1;
    Controller c(argv[3], hash);
    if (!c.open(std::atoi(argv[2])) || !c.handshake())
        return 1;
    for (size_t i = 0; i < runs.size(); i++)
        if (runs[i].controlled && !c.control_run((uint32_t)i, runs[i]))
            return 1;
    if (!c.finish((uint32_t)(runs.size() - 1)))
        return 1;
    std::fprintf(stderr, "fastdds_controller: done\n");
    return 0;
}
